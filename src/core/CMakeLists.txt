rpk_add_module(core
  SOURCES
    point_cloud.cpp
    transforms.cpp
    image.cpp
    camera.cpp
    parallel.cpp
    random.cpp
    triangle_mesh.cpp
    trajectory.cpp
    umeyama.cpp
    principal_axes.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb)
