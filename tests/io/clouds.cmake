# Tests of point cloud, mesh and image I/O.
list(APPEND RPK_IO_TEST_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/test_ply.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_pcd.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_text_cloud.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_mesh_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_png.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_range_scan_conf.cpp
)
