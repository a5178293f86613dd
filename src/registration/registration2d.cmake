# 2D ICP (point-to-point, point-to-line) on SE(2).
list(APPEND RPK_REGISTRATION_SOURCES ${CMAKE_CURRENT_LIST_DIR}/icp_2d.cpp)
list(APPEND RPK_REGISTRATION_SOURCES ${CMAKE_CURRENT_LIST_DIR}/nearest_grid_2d.cpp)
