# rpk::sim: parts, Embree ray casting, sensor models, bin / room / floor scenes (Bullet physics).
find_package(embree 3 REQUIRED)
find_package(PkgConfig REQUIRED)
# Bullet's single-precision build; headers and library must agree (see ../shared/PLATFORM.md).
pkg_check_modules(RPK_BULLET REQUIRED IMPORTED_TARGET bullet)
rpk_add_module(sim
  SOURCES
    mesh_tools.cpp
    internal/mesh_builder.cpp
    parts.cpp
    primitives.cpp
    convex_hull.cpp
    raycast_scene.cpp
    rgbd_camera.cpp
    structured_light_scanner.cpp
    bin_scene.cpp
    output_folder.cpp
    laser2d.cpp
    floor_scene.cpp
    thermal_camera.cpp
    room_scene.cpp
  PUBLIC_DEPS rpk_core rpk_io
  PRIVATE_DEPS embree TBB::tbb PkgConfig::RPK_BULLET nlohmann_json::nlohmann_json)
