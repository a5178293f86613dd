# CLI tests of rpk downsample and rpk normals.
list(APPEND RPK_CLI_TEST_SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_filters.cpp)
