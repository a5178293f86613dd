# rpk::io fragment: TUM / ICL-NUIM RGB-D sequences and trajectory files (TUM, KITTI, Redwood .log).
list(APPEND RPK_IO_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/trajectory_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rgbd_sequence.cpp
)
# calib.json parsing (header-only; PRIVATE so it does not leak into rpk/io headers).
set(RPK_IO_EXTRA_DEPS nlohmann_json::nlohmann_json)
