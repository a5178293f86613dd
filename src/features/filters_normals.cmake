# Filters (voxel grid, subsampling, crop, outlier removal) and normal estimation.
list(APPEND RPK_FEATURES_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/voxel_downsample.cpp
  ${CMAKE_CURRENT_LIST_DIR}/subsample.cpp
  ${CMAKE_CURRENT_LIST_DIR}/crop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/outlier_removal.cpp
  ${CMAKE_CURRENT_LIST_DIR}/normals.cpp
)
