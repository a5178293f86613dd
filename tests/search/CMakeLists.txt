# test_search: KdTree (3D / 2D, vs brute force) and VoxelHashMap.
rpk_add_test(test_search
  SOURCES test_kd_tree.cpp test_voxel_hash_map.cpp
  LIBS rpk_search)
