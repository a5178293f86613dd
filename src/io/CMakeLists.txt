# rpk::io. Sources come from one fragment per area so that parallel work touches separate files.
set(RPK_IO_SOURCES atomic_file.cpp)
include(${CMAKE_CURRENT_LIST_DIR}/clouds.cmake OPTIONAL)     # clouds, meshes, images
include(${CMAKE_CURRENT_LIST_DIR}/sequences.cmake OPTIONAL)  # TUM / ICL-NUIM sequences, trajectories
include(${CMAKE_CURRENT_LIST_DIR}/laser.cmake OPTIONAL)      # CARMEN logs, Freiburg relations
rpk_add_module(io SOURCES ${RPK_IO_SOURCES} PUBLIC_DEPS rpk_core PRIVATE_DEPS ZLIB::ZLIB PNG::PNG ${RPK_IO_EXTRA_DEPS})
