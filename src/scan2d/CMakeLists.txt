# rpk::scan2d: line extraction, directional endpoints, endpoint matching, 2D laser odometry (seed 004).
# Takes scans as plain structs; reading CARMEN logs is rpk::io's job (the CLI wires the two).
rpk_add_module(scan2d
  SOURCES
    laser_scan.cpp
    line_extraction.cpp
    endpoint_matching.cpp
    scan_matcher.cpp
    laser_odometry.cpp
  PUBLIC_DEPS rpk_core rpk_registration)
