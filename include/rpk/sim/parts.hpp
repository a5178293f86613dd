#pragma once
// Parametric industrial parts generated in code as closed, outward-oriented triangle meshes (units:
// metres, model frame as documented per part). Some are deliberately similar, as in workpiece
// recognition benchmarks: hex_nut vs thin_nut (same hexagon, half the height), shaft vs
// stepped_shaft (one extra step).
#include <string>
#include <vector>

#include "rpk/core/triangle_mesh.hpp"

namespace rpk::sim {

/// Disc with a central bore and a ring of bolt holes; axis z, bottom face at z = 0.
struct FlangeSettings {
  double outer_radius = 0.045;        ///< [m]
  double bore_radius = 0.014;         ///< [m]
  double bolt_circle_radius = 0.031;  ///< [m]
  double bolt_hole_radius = 0.0045;   ///< [m]
  int bolt_count = 6;
  double thickness = 0.010;           ///< [m]
  int samples_per_edge = 6;           ///< tessellation: points per sector edge (4x per bolt hole)
};

/// L profile in the x-z plane extruded along y: a base leg along x and an upright leg along z.
struct LBracketSettings {
  double base_length = 0.060;   ///< [m] along x
  double upright_height = 0.045;  ///< [m] along z
  double width = 0.030;         ///< [m] along y
  double thickness = 0.006;     ///< [m]
};

/// Hexagonal nut with a round hole (thread not modelled); axis z, bottom at z = 0.
struct HexNutSettings {
  double across_flats = 0.024;  ///< [m]
  double thickness = 0.013;     ///< [m]
  double hole_radius = 0.0080;  ///< [m]
  int segments = 36;            ///< multiple of 6
};

/// Hex head (z in [0, head_height]) on a round shank (z in [-shank_length, 0]).
struct HexBoltSettings {
  double across_flats = 0.018;  ///< [m]
  double head_height = 0.0075;  ///< [m]
  double shank_radius = 0.006;  ///< [m]
  double shank_length = 0.040;  ///< [m]
  int segments = 36;            ///< multiple of 6
};

/// Flat ring; axis z, bottom at z = 0.
struct WasherSettings {
  double outer_radius = 0.0125;  ///< [m]
  double inner_radius = 0.0065;  ///< [m]
  double thickness = 0.0025;     ///< [m]
  int segments = 48;
};

struct ShaftStep {
  double radius = 0.01;  ///< [m]
  double length = 0.03;  ///< [m]
};

/// Solid of revolution of consecutive cylinders along z, starting at z = 0.
struct ShaftSettings {
  std::vector<ShaftStep> steps = {{0.010, 0.030}, {0.0075, 0.025}};
  int segments = 36;
};

/// Bent tube: the centre line is an arc of bend_radius about the z axis in the x-y plane, from
/// angle 0 to bend_angle; the cross-section is an annulus.
struct PipeElbowSettings {
  double bend_radius = 0.040;   ///< [m]
  double outer_radius = 0.014;  ///< [m]
  double inner_radius = 0.011;  ///< [m]
  double bend_angle = 1.5707963267948966;  ///< [rad]
  int bend_segments = 16;
  int segments = 24;
};

TriangleMesh make_flange(const FlangeSettings& settings = {});
TriangleMesh make_l_bracket(const LBracketSettings& settings = {});
TriangleMesh make_hex_nut(const HexNutSettings& settings = {});
TriangleMesh make_hex_bolt(const HexBoltSettings& settings = {});
TriangleMesh make_washer(const WasherSettings& settings = {});
TriangleMesh make_shaft(const ShaftSettings& settings = {});
TriangleMesh make_pipe_elbow(const PipeElbowSettings& settings = {});

/// A named model for scenes: built-in parts or meshes loaded from files.
struct PartModel {
  std::string name;   ///< e.g. "hex_nut"; used for models/<name>.ply
  int class_id = 0;   ///< index in the catalogue
  TriangleMesh mesh;  ///< model frame, metres
};

/// The built-in catalogue with default sizes, class ids 0..8 in this order:
/// flange, l_bracket, hex_nut, thin_nut, hex_bolt, washer, shaft, stepped_shaft, pipe_elbow.
std::vector<PartModel> builtin_parts();
/// Names of builtin_parts() in catalogue order.
std::vector<std::string> builtin_part_names();
/// One built-in part by name; throws InvalidArgument listing the known names.
PartModel builtin_part(const std::string& name);

}  // namespace rpk::sim
