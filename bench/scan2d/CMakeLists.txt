# bench_scan2d: time per scan match for every method of rpk::scan2d on consecutive real scans
# (Intel 180 beams, FR079 360 beams; synthetic scans when the data is absent).
add_executable(bench_scan2d bench_scan2d.cpp ${PROJECT_SOURCE_DIR}/tests/scan2d/room_raycaster.cpp)
target_include_directories(bench_scan2d PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_scan2d PRIVATE rpk::scan2d rpk::io benchmark::benchmark)
target_compile_definitions(bench_scan2d PRIVATE RPK_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
rpk_set_warnings(bench_scan2d)
