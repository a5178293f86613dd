// Writes the viewer page the browser test opens: a labelled sphere cloud, a coloured plane cloud, a
// mesh, a trajectory and two boxes. Usage: make_viewer_test_page OUT.html
#include <cstdio>
#include <fstream>

#include "rpk/viz/viewer.hpp"
#include "testing/scenes.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_viewer_test_page OUT.html\n");
    return 2;
  }
  using namespace rpk;
  PointCloud sphere = test::sphere_cloud(4000, 1.0f, 2);
  sphere.labels.resize(sphere.size());
  for (std::size_t i = 0; i < sphere.size(); ++i) sphere.labels[i] = sphere.positions[i].z() > 0 ? 1 : 2;
  PointCloud plane = test::plane_cloud(3000, 2.0f, 3);
  for (auto& p : plane.positions) p.z() -= 1.2f;
  TriangleMesh mesh;
  mesh.vertices = {{1.5f, 1.5f, 0}, {2.5f, 1.5f, 0}, {2.0f, 2.5f, 0.8f}};
  mesh.triangles = {{0, 1, 2}};
  viz::ViewerScene scene;
  scene.clouds = {{"sphere", &sphere}, {"floor", &plane}};
  scene.meshes = {{"tent", &mesh}};
  viz::ViewerScene::Path path{"path", {}};
  for (int i = 0; i <= 40; ++i) path.points.push_back(Vector3f(-2.0f + 0.1f * float(i), -1.8f, -1.0f));
  scene.trajectories = {path};
  scene.boxes = {{"detections", {{Vector3d(-1.5, 1.5, -0.8), Vector3d(0.6, 0.4, 0.8), 0.3, "car"},
                                 {Vector3d(1.5, -1.0, -0.8), Vector3d(0.3, 0.3, 0.8), 0.0, "person"}}}};
  viz::ViewerSettings settings;
  settings.title = "rpk viewer test";
  settings.max_points_per_cloud = 2500;  // the sphere is decimated: 2500 of 4000
  const auto page = viz::build_viewer_page(scene, settings);
  std::ofstream(argv[1], std::ios::binary) << page.html;
  return 0;
}
