# rpk::search: the k-d tree (own build and search, pimpl) and the voxel hash map.
rpk_add_module(search
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/kd_tree.cpp
    ${CMAKE_CURRENT_LIST_DIR}/voxel_hash_map.cpp
  PUBLIC_DEPS rpk_core)
