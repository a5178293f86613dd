rpk_add_test(test_sim
  SOURCES test_parts.cpp test_sensors.cpp test_bin.cpp test_floor.cpp test_room.cpp
  LIBS rpk_sim)
