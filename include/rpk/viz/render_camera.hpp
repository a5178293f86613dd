#pragma once
// The virtual camera of the point / mesh renderer: pose, projection, and the orbit presets (front, top,
// iso) fitted to a bounding box. Camera frame as everywhere in rpk: x right, y down, z forward.
#include <string>

#include "rpk/core/point_cloud.hpp"
#include "rpk/core/transforms.hpp"

namespace rpk::viz {

enum class Projection { perspective, orthographic };
enum class ViewPreset { front, top, iso };

struct RenderCamera {
  Projection projection = Projection::perspective;
  Isometry3d T_world_camera = Isometry3d::Identity();  ///< camera pose in the world
  double vertical_fov_deg = 45.0;  ///< [deg] perspective only
  double ortho_height = 2.0;       ///< [m] visible height of the image, orthographic only
  double near = 1e-3;              ///< [m] points closer than this (or behind) are not drawn

  /// Throws InvalidArgument on a non-finite pose, fov outside (0, 180) or ortho_height <= 0.
  void validate() const;
  /// Focal length [px] for an image `height_px` tall (perspective) or pixels per metre (orthographic).
  double pixels_per_unit(int height_px) const;
};

/// Camera looking from `eye` at `target` with `up` pointing up in the image. Throws InvalidArgument
/// when eye == target or up is parallel to the viewing direction.
RenderCamera look_at(const Vector3d& eye, const Vector3d& target, const Vector3d& up = Vector3d::UnitZ(),
                     Projection projection = Projection::perspective);

/// "front" | "top" | "iso" -> preset; throws InvalidArgument naming the accepted names.
ViewPreset view_preset_from_name(const std::string& name);

/// A preset view whose image holds the whole box with a small margin. With up = +z: top looks down -z
/// with +y up in the image, front looks along +y, iso from (+x, -y, +z); another `up` (e.g. +y for
/// scans and meshes stored y-up) rotates these directions with it. Empty boxes give a unit view.
RenderCamera fit_view(const AxisAlignedBox& bounds, ViewPreset preset, int width, int height,
                      Projection projection = Projection::perspective, const Vector3d& up = Vector3d::UnitZ());

/// Camera from JSON text: {"projection": "perspective"|"orthographic", "eye": [x,y,z], "target": [x,y,z],
/// "up": [x,y,z], "fov_deg": 45, "ortho_height": 2} or {"T_world_camera": 4x4 row-major, ...}.
/// `source` names the file in error messages; throws ParseError on bad JSON or a missing field.
RenderCamera parse_render_camera_json(const std::string& text, const std::string& source = "camera");

}  // namespace rpk::viz
