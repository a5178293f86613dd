# rpk scan2d / rpk eval relations end-to-end (synthetic CARMEN logs rendered by the scan2d test ray caster).
list(APPEND RPK_CLI_TEST_SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_scan2d.cpp ${CMAKE_CURRENT_LIST_DIR}/../scan2d/room_raycaster.cpp)
