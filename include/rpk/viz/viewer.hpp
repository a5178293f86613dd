#pragma once
// The browser viewer: one self-contained HTML page (three.js compiled in, no network needed) showing
// clouds, meshes, trajectories and detection boxes with orbit controls, a point size slider, a
// colour-by selector and per-layer visibility. Large clouds are decimated for the page, with a fixed
// seed, and the page shows how many points it holds of how many.
#include <cstdint>
#include <string>
#include <vector>

#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/core/triangle_mesh.hpp"

namespace rpk::viz {

struct ViewerBox {
  Vector3d center = Vector3d::Zero();  ///< [m]
  Vector3d size = Vector3d::Ones();    ///< [m] full extents along the box axes
  double yaw = 0.0;                    ///< [rad] rotation about z
  std::string label;                   ///< boxes with the same label share a colour
};

/// Layers of one page. Non-owning pointers: the clouds and meshes must outlive build_viewer_page.
struct ViewerScene {
  struct Cloud { std::string name; const PointCloud* cloud = nullptr; };
  struct Mesh { std::string name; const TriangleMesh* mesh = nullptr; };
  struct Path { std::string name; std::vector<Vector3f> points; };
  struct Boxes { std::string name; std::vector<ViewerBox> boxes; };
  std::vector<Cloud> clouds;
  std::vector<Mesh> meshes;
  std::vector<Path> trajectories;
  std::vector<Boxes> boxes;
};

struct ViewerSettings {
  std::string title = "rpk viewer";
  std::size_t max_points_per_cloud = 300'000;  ///< larger clouds are decimated (uniform sample, fixed seed)
  std::size_t max_triangles = 1'000'000;       ///< larger meshes are refused (InvalidArgument)
  float point_size = 2.0f;                     ///< [px] initial slider value
  std::uint64_t seed = 11;                     ///< decimation seed
};

struct ViewerLayerSummary {
  std::string name;
  std::string kind;        ///< cloud, mesh, trajectory, boxes
  std::size_t shown = 0;   ///< points / triangles / poses / boxes on the page
  std::size_t total = 0;   ///< in the input (finite ones for clouds)
};

struct ViewerPage {
  std::string html;
  std::vector<ViewerLayerSummary> layers;
  std::vector<std::string> color_modes;  ///< offered by the colour-by selector
};

/// Builds the page. Throws InvalidArgument when the scene is empty (no layer at all), a pointer is null,
/// or a mesh exceeds max_triangles. Non-finite points are dropped (counted out of `total`).
ViewerPage build_viewer_page(const ViewerScene& scene, const ViewerSettings& settings = {});

/// Boxes from JSON text: {"boxes": [{"center": [x,y,z], "size": [dx,dy,dz], "yaw": 0.3, "label": "car"}, ...]}
/// (a bare array works too). `source` names the file in ParseError messages.
std::vector<ViewerBox> parse_viewer_boxes_json(const std::string& text, const std::string& source = "boxes");

}  // namespace rpk::viz
