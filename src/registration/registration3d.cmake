# 3D registration: ICP family, robust kernels, target preprocessing, feature matching, RANSAC, FGR.
list(APPEND RPK_REGISTRATION_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/robust_kernel.cpp
  ${CMAKE_CURRENT_LIST_DIR}/registration_target.cpp
  ${CMAKE_CURRENT_LIST_DIR}/icp.cpp
)
list(APPEND RPK_REGISTRATION_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/correspondences.cpp
  ${CMAKE_CURRENT_LIST_DIR}/global_ransac.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fgr.cpp
)
list(APPEND RPK_REGISTRATION_SOURCES ${CMAKE_CURRENT_LIST_DIR}/registration_pipeline.cpp)
