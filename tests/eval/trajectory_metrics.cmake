# rpk::eval tests: ATE / RPE.
list(APPEND RPK_EVAL_TEST_SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_trajectory_metrics.cpp)
