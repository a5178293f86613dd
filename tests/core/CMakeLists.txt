rpk_add_test(test_core
  SOURCES test_point_cloud.cpp test_transforms.cpp test_camera.cpp test_parallel.cpp
  LIBS rpk_core)
