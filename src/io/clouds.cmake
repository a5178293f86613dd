# rpk::io sources for point clouds, meshes and images (PLY, PCD, text clouds, STL / OBJ, PNG).
list(APPEND RPK_IO_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/internal/file_bytes.cpp
  ${CMAKE_CURRENT_LIST_DIR}/internal/cloud_fields.cpp
  ${CMAKE_CURRENT_LIST_DIR}/internal/lzf.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ply.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pcd.cpp
  ${CMAKE_CURRENT_LIST_DIR}/text_cloud.cpp
  ${CMAKE_CURRENT_LIST_DIR}/point_cloud_io.cpp
)
list(APPEND RPK_IO_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/mesh_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/image_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/range_scan_conf.cpp
)
