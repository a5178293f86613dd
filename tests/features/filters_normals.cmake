# Filters and normals tests of rpk::features.
list(APPEND RPK_FEATURES_TEST_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/test_filters.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_normals.cpp
)
