# rpk::io tests: trajectory files and TUM / ICL-NUIM RGB-D sequences.
list(APPEND RPK_IO_TEST_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/test_trajectory_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_rgbd_sequence.cpp
)
