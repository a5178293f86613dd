# 2D laser logs: CARMEN (FLASER / RLASER / ROBOTLASER1 / ODOM / PARAM, .gz) and Freiburg relation files.
list(APPEND RPK_IO_SOURCES ${CMAKE_CURRENT_LIST_DIR}/carmen.cpp ${CMAKE_CURRENT_LIST_DIR}/relations.cpp)
