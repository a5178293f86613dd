rpk_add_test(test_recognition
  SOURCES test_vector_pairs.cpp test_detection.cpp test_hypothesis_verification.cpp test_bin_structure.cpp recognition_scenes.cpp
          test_rotation_symmetry.cpp test_axis_seeds.cpp
          pose_clustering_reference.cpp
  LIBS rpk_recognition rpk_io)
rpk_add_test(test_ppf
  SOURCES test_ppf.cpp recognition_scenes.cpp
  LIBS rpk_recognition rpk_io)
rpk_add_test(test_grf SOURCES test_grf.cpp recognition_scenes.cpp LIBS rpk_recognition rpk_io)
