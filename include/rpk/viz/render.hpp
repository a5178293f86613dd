#pragma once
// CPU renderer for point clouds and triangle meshes: z-buffered screen-space disk splats and scan-line
// triangles, headlight shading from normals (or depth cueing without), colour by RGB / label / scalar
// with a viridis colour bar, several clouds in one picture. The result is an image; write it with
// rpk::io::write_color_png.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "rpk/core/image.hpp"
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/triangle_mesh.hpp"
#include "rpk/viz/color_map.hpp"
#include "rpk/viz/render_camera.hpp"

namespace rpk::viz {

enum class ColorBy {
  automatic,  ///< rgb if present, else label if present, else height
  rgb,        ///< the cloud's colours
  label,      ///< palette colour per label (label_color)
  height,     ///< viridis of z
  normal,     ///< normal components mapped to RGB (n * 0.5 + 0.5)
  curvature,  ///< viridis of the curvature attribute
  field,      ///< viridis of a named scalar field (ColorSpec::field)
  uniform,    ///< one colour for the whole layer (overlays)
};

/// "rgb", "label", "height", "normal", "curvature", "field:NAME", "auto" -> spec; throws InvalidArgument.
struct ColorSpec {
  ColorBy mode = ColorBy::automatic;
  std::string field;                   ///< scalar field name for ColorBy::field
  Color uniform_color{0.2f, 0.4f, 0.8f};  ///< for ColorBy::uniform
  std::optional<ScalarRange> range;    ///< scalar range; default: robust_range over all scalar layers
};
ColorSpec color_spec_from_name(const std::string& name);

/// One cloud in the picture. Non-owning: `cloud` must outlive the render call.
struct CloudLayerRef {
  const PointCloud* cloud = nullptr;
  ColorSpec color;
  std::string name;  ///< shown in the legend of overlays
};

/// One mesh in the picture. Non-owning: `mesh` must outlive the render call.
struct MeshLayerRef {
  const TriangleMesh* mesh = nullptr;
  Color color{0.75f, 0.75f, 0.75f};  ///< used when the mesh has no vertex colours
  std::string name;
};

struct RenderSettings {
  int width = 1280;                  ///< [px]
  int height = 960;                  ///< [px]
  float point_size = 2.0f;           ///< [px] splat diameter
  Color background{1.0f, 1.0f, 1.0f};
  bool shading = true;               ///< headlight shading (normals) or depth cueing (no normals)
  bool color_bar = true;             ///< draw a colour bar when some layer is coloured by a scalar
  bool legend = true;                ///< draw layer names when more than one layer is named
  std::size_t max_points = 20'000'000;  ///< larger scenes are decimated (fixed seed) to this many points
  std::uint64_t seed = 7;            ///< decimation seed
};

struct RenderResult {
  ColorImage image;
  std::size_t points_total = 0;       ///< points in all layers
  std::size_t points_non_finite = 0;  ///< skipped NaN / Inf positions
  std::size_t points_decimated = 0;   ///< left out to stay under max_points
  std::size_t points_visible = 0;     ///< projected in front of the camera and inside the image
  std::size_t triangles_drawn = 0;    ///< triangles with at least one covered pixel
  std::optional<ScalarRange> color_bar_range;  ///< the scalar range of the colour bar, if one was drawn
  std::string color_bar_label;
  std::vector<std::string> notes;     ///< what the picture does not show and why (empty scene, decimation)
  bool empty() const { return points_visible == 0 && triangles_drawn == 0; }
};

/// Renders clouds then meshes into one z-buffer. An empty scene (or one with no finite point) gives a
/// background picture with a note written in it, and the note in `notes`. Throws InvalidArgument on
/// bad settings (size, point size), a null layer, or a colour mode whose attribute a cloud lacks.
RenderResult render_scene(const std::vector<CloudLayerRef>& clouds, const std::vector<MeshLayerRef>& meshes,
                          const RenderCamera& camera, const RenderSettings& settings = {});

/// Bounding box over all layers (finite positions and vertices).
AxisAlignedBox scene_bounds(const std::vector<CloudLayerRef>& clouds, const std::vector<MeshLayerRef>& meshes);

/// Per-point colours of one cloud as the renderer would use them (scalar modes use `range`).
std::vector<Color> point_colors(const PointCloud& cloud, const ColorSpec& spec, const ScalarRange& range);
/// The scalar a ColorSpec maps (height, curvature, field); empty for non-scalar modes.
std::vector<float> scalar_values(const PointCloud& cloud, const ColorSpec& spec);
/// ColorBy::automatic resolved for this cloud.
ColorBy resolved_mode(const PointCloud& cloud, const ColorSpec& spec);

}  // namespace rpk::viz
