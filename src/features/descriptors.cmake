# Local descriptors: FPFH.
list(APPEND RPK_FEATURES_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/fpfh.cpp
)
