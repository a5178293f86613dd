# test_search: KdTree (3D / 2D, vs brute force; the all-points k-NN and the coherent batch hybrid vs per-query search), VoxelHashMap and the LargeBuffer scratch array.
rpk_add_test(test_search
  SOURCES test_kd_tree.cpp test_kd_tree_self.cpp test_kd_tree_coherent.cpp test_voxel_hash_map.cpp test_large_buffer.cpp
  LIBS rpk_search)
