rpk_add_test(test_recognition
  SOURCES test_vector_pairs.cpp test_detection.cpp
  LIBS rpk_recognition rpk_io)
