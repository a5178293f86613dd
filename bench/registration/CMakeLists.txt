# Registration benchmarks: Google Benchmark kernels (bench_registration) and the peer driver
# (bench_registration_pairs, compared with open3d_registration.py by run.sh).
if(TARGET rpk_registration AND TARGET rpk_io)
  add_executable(bench_registration ${CMAKE_CURRENT_SOURCE_DIR}/bench_registration.cpp)
  target_link_libraries(bench_registration PRIVATE rpk::registration benchmark::benchmark)
  rpk_set_warnings(bench_registration)
  add_executable(bench_registration_pairs ${CMAKE_CURRENT_SOURCE_DIR}/bench_registration_pairs.cpp)
  target_link_libraries(bench_registration_pairs PRIVATE rpk::registration rpk::io nlohmann_json::nlohmann_json)
  rpk_set_warnings(bench_registration_pairs)
endif()
