# bench_scan2d: time per scan match for every method of rpk::scan2d on consecutive real scans
# (Intel 180 beams, FR079 360 beams; synthetic scans when the data is absent).
add_executable(bench_scan2d bench_scan2d.cpp ${PROJECT_SOURCE_DIR}/tests/scan2d/room_raycaster.cpp)
target_include_directories(bench_scan2d PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_scan2d PRIVATE rpk::scan2d rpk::io benchmark::benchmark)
target_compile_definitions(bench_scan2d PRIVATE RPK_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
rpk_set_warnings(bench_scan2d)

# PCL peer (RPK_WITH_PEERS=ON): pcl::IterativeClosestPoint on the same scan pairs and guesses, with the time ratio.
if(RPK_WITH_PEERS)
  enable_language(C)  # PCL's config pulls in VTK, whose MPI lookup needs C
  find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search registration)
  add_executable(bench_scan2d_pcl_icp pcl_icp_peer.cpp)
  target_include_directories(bench_scan2d_pcl_icp SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(bench_scan2d_pcl_icp PRIVATE ${PCL_DEFINITIONS} RPK_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  target_link_libraries(bench_scan2d_pcl_icp PRIVATE rpk::scan2d rpk::io ${PCL_LIBRARIES})
  rpk_set_warnings(bench_scan2d_pcl_icp)
  # GCC 12 flags Eigen SSE loads inlined from PCL headers (registration templates) as -Warray-bounds.
  target_compile_options(bench_scan2d_pcl_icp PRIVATE -Wno-array-bounds)
endif()
