# Exactness of the fast global-registration paths (brute-force matcher, RANSAC early abandon, tuple test).
list(APPEND RPK_REGISTRATION_TEST_SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_global_solvers_exact.cpp)
