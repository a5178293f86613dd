#pragma once
// PointCloud: one contiguous array per attribute (DESIGN rule 4). Positions are float; an optional
// attribute is present when its array has exactly one entry per point (has_normals() etc.).
// Algorithms are free functions elsewhere; this type only stores and checks.
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rpk {

using Vector3f = Eigen::Vector3f;
using Vector3d = Eigen::Vector3d;
using Vector2f = Eigen::Vector2f;
using Vector2d = Eigen::Vector2d;

struct AxisAlignedBox {
  Vector3f min = Vector3f::Constant(std::numeric_limits<float>::infinity());
  Vector3f max = Vector3f::Constant(-std::numeric_limits<float>::infinity());
  bool empty() const { return !(min.array() <= max.array()).all(); }
  Vector3f extent() const { return empty() ? Vector3f::Zero() : Vector3f(max - min); }
  Vector3f center() const { return 0.5f * (min + max); }
  float diagonal() const { return extent().norm(); }
  bool contains(const Vector3f& p) const { return (p.array() >= min.array()).all() && (p.array() <= max.array()).all(); }
};

class PointCloud {
 public:
  std::vector<Vector3f> positions;     ///< [m] (or the file's unit)
  std::vector<Vector3f> normals;       ///< unit vectors
  std::vector<Vector3f> colors;        ///< RGB in [0, 1]
  std::vector<float> intensities;      ///< sensor intensity / remission, unitless
  std::vector<std::int32_t> labels;    ///< instance or segment label, -1 = none
  std::vector<float> curvatures;       ///< surface variation lambda0 / (l0 + l1 + l2)
  /// Further per-point scalar attributes by name (e.g. "class", "confidence", PLY extra properties).
  std::map<std::string, std::vector<float>> scalar_fields;
  /// Organized clouds (from a depth image) keep their image grid; 0 x 0 for unorganized clouds.
  int width = 0;
  int height = 0;

  PointCloud() = default;
  explicit PointCloud(std::vector<Vector3f> points) : positions(std::move(points)) {}

  std::size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
  bool is_organized() const { return width > 0 && height > 0 && std::size_t(width) * std::size_t(height) == size(); }

  bool has_normals() const { return !empty() && normals.size() == size(); }
  bool has_colors() const { return !empty() && colors.size() == size(); }
  bool has_intensities() const { return !empty() && intensities.size() == size(); }
  bool has_labels() const { return !empty() && labels.size() == size(); }
  bool has_curvatures() const { return !empty() && curvatures.size() == size(); }
  bool has_scalar_field(const std::string& name) const;

  /// Size-checked access to a named scalar field; throws InvalidArgument naming the field if absent.
  const std::vector<float>& scalar_field(const std::string& name) const;
  std::vector<float>& scalar_field(const std::string& name);

  /// Throws InvalidArgument if an optional attribute is non-empty but has the wrong length.
  void check_consistent() const;

  /// Reserve every present attribute (and positions) for n points.
  void reserve(std::size_t n);
  /// Remove all points and attributes.
  void clear();
};

/// Copy of `cloud` with positions (and normals) moved by T_target_source.
PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T_target_source);
/// In-place version of transformed().
void transform_in_place(PointCloud& cloud, const Eigen::Isometry3d& T_target_source);
/// Points of `cloud` at `indices`, with every attribute that is present. Throws on an out-of-range index.
PointCloud select(const PointCloud& cloud, const std::vector<std::size_t>& indices);
/// a followed by b. An attribute survives when both have it (or one side is empty).
PointCloud concatenate(const PointCloud& a, const PointCloud& b);
/// Axis-aligned bounding box of the finite positions.
AxisAlignedBox bounding_box(const PointCloud& cloud);
/// Indices of the points whose position is finite (no NaN / Inf).
std::vector<std::size_t> finite_indices(const PointCloud& cloud);
/// Copy without non-finite positions; organized structure is dropped if anything was removed.
PointCloud remove_non_finite(const PointCloud& cloud);
/// Names of the attributes present, e.g. {"positions", "normals", "labels", "class"}.
std::vector<std::string> attribute_names(const PointCloud& cloud);

}  // namespace rpk
