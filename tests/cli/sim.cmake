# CLI tests of rpk sim bin|room|floor.
list(APPEND RPK_CLI_TEST_SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_sim.cpp)
