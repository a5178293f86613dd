# CLI tests of rpk eval ate|rpe.
list(APPEND RPK_CLI_TEST_SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_eval.cpp)
