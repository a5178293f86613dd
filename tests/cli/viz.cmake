# CLI tests of rpk render, rpk plot and rpk view.
list(APPEND RPK_CLI_TEST_SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_viz.cpp)
