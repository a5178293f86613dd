# test_search: KdTree (3D / 2D, vs brute force), VoxelHashMap and the LargeBuffer scratch array.
rpk_add_test(test_search
  SOURCES test_kd_tree.cpp test_voxel_hash_map.cpp test_large_buffer.cpp
  LIBS rpk_search)
