# rpk::scan2d tests: synthetic rooms rendered by a small exact ray caster, plus Intel scans when present.
rpk_add_test(test_scan2d
  SOURCES room_raycaster.cpp test_lines_endpoints.cpp test_scan_matching.cpp test_laser_odometry.cpp test_nearest_grid_2d.cpp
  LIBS rpk_scan2d rpk_registration rpk_io rpk_eval)
