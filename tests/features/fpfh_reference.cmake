# FPFH against a brute-force transcription of Rusu et al. 2009 (uses the registration scene helpers, listed in descriptors.cmake).
list(APPEND RPK_FEATURES_TEST_SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_fpfh_reference.cpp)
