# Recognition benchmarks. bench_recognition_peers runs rpk's vector-pair and PPF detectors side by side
# with OpenCV's surface_matching PPF and PCL's PPFRegistration (peers, so only with RPK_WITH_PEERS=ON);
# run_peers.sh drives it.
if(RPK_WITH_PEERS AND TARGET rpk_recognition AND TARGET rpk_io)
  enable_language(C)  # PCL's config pulls in VTK, whose MPI lookup needs C
  find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search features filters registration)
  # Debian's libopencv-contrib-dev ships no OpenCVConfig.cmake (that is in libopencv-dev): find the two
  # libraries and the header folder directly.
  find_path(RPK_OPENCV_INCLUDE opencv2/surface_matching.hpp PATH_SUFFIXES opencv4 REQUIRED)
  find_library(RPK_OPENCV_CORE opencv_core REQUIRED)
  find_library(RPK_OPENCV_SURFACE_MATCHING opencv_surface_matching REQUIRED)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  add_executable(bench_recognition_peers ${CMAKE_CURRENT_SOURCE_DIR}/bench_recognition_peers.cpp)
  target_include_directories(bench_recognition_peers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${RPK_OPENCV_INCLUDE})
  target_compile_definitions(bench_recognition_peers PRIVATE ${PCL_DEFINITIONS}
    RPK_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_recognition_peers PRIVATE rpk::recognition rpk::io rpk::sim
    ${PCL_LIBRARIES} ${RPK_OPENCV_SURFACE_MATCHING} ${RPK_OPENCV_CORE} OpenMP::OpenMP_CXX)
  rpk_set_warnings(bench_recognition_peers)
endif()
