#include "rpk/core/point_cloud.hpp"

#include <cmath>

#include "rpk/core/error.hpp"

namespace rpk {

namespace {
template <class V>
void check_attribute(const V& values, std::size_t n, const char* name) {
  if (!values.empty() && values.size() != n)
    throw InvalidArgument(std::string("point cloud attribute '") + name + "' has " + std::to_string(values.size()) +
                          " entries for " + std::to_string(n) + " points");
}

template <class V>
void append_selected(V& out, const V& in, const std::vector<std::size_t>& indices) {
  if (in.empty()) return;
  out.reserve(indices.size());
  for (std::size_t i : indices) out.push_back(in[i]);
}

// Concatenate one attribute: kept when both sides have it, or when one side has no points at all.
template <class V>
V concat_attribute(const V& a, std::size_t na, const V& b, std::size_t nb) {
  const bool a_has = na > 0 && a.size() == na;
  const bool b_has = nb > 0 && b.size() == nb;
  if ((a_has || na == 0) && (b_has || nb == 0) && (a_has || b_has)) {
    V out;
    out.reserve(a.size() + b.size());
    out.insert(out.end(), a.begin(), a.end());
    out.insert(out.end(), b.begin(), b.end());
    return out;
  }
  return {};
}
}  // namespace

bool PointCloud::has_scalar_field(const std::string& name) const {
  auto it = scalar_fields.find(name);
  return it != scalar_fields.end() && !empty() && it->second.size() == size();
}

const std::vector<float>& PointCloud::scalar_field(const std::string& name) const {
  auto it = scalar_fields.find(name);
  if (it == scalar_fields.end()) throw InvalidArgument("point cloud has no scalar field '" + name + "'");
  return it->second;
}

std::vector<float>& PointCloud::scalar_field(const std::string& name) {
  auto it = scalar_fields.find(name);
  if (it == scalar_fields.end()) throw InvalidArgument("point cloud has no scalar field '" + name + "'");
  return it->second;
}

void PointCloud::check_consistent() const {
  const std::size_t n = size();
  check_attribute(normals, n, "normals");
  check_attribute(colors, n, "colors");
  check_attribute(intensities, n, "intensities");
  check_attribute(labels, n, "labels");
  check_attribute(curvatures, n, "curvatures");
  for (const auto& [name, values] : scalar_fields) check_attribute(values, n, name.c_str());
  if ((width != 0 || height != 0) && std::size_t(width) * std::size_t(height) != n)
    throw InvalidArgument("organized point cloud is " + std::to_string(width) + " x " + std::to_string(height) +
                          " but has " + std::to_string(n) + " points");
}

void PointCloud::reserve(std::size_t n) {
  positions.reserve(n);
  if (!normals.empty()) normals.reserve(n);
  if (!colors.empty()) colors.reserve(n);
  if (!intensities.empty()) intensities.reserve(n);
  if (!labels.empty()) labels.reserve(n);
  if (!curvatures.empty()) curvatures.reserve(n);
  for (auto& [name, values] : scalar_fields) values.reserve(n);
}

void PointCloud::clear() { *this = PointCloud(); }

void transform_in_place(PointCloud& cloud, const Eigen::Isometry3d& T) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (auto& p : cloud.positions) p = R * p + t;
  for (auto& n : cloud.normals) n = R * n;
}

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T) {
  PointCloud out = cloud;
  transform_in_place(out, T);
  return out;
}

PointCloud select(const PointCloud& cloud, const std::vector<std::size_t>& indices) {
  const std::size_t n = cloud.size();
  for (std::size_t i : indices)
    if (i >= n) throw InvalidArgument("select: index " + std::to_string(i) + " out of range for " + std::to_string(n) + " points");
  PointCloud out;
  append_selected(out.positions, cloud.positions, indices);
  if (cloud.has_normals()) append_selected(out.normals, cloud.normals, indices);
  if (cloud.has_colors()) append_selected(out.colors, cloud.colors, indices);
  if (cloud.has_intensities()) append_selected(out.intensities, cloud.intensities, indices);
  if (cloud.has_labels()) append_selected(out.labels, cloud.labels, indices);
  if (cloud.has_curvatures()) append_selected(out.curvatures, cloud.curvatures, indices);
  for (const auto& [name, values] : cloud.scalar_fields)
    if (values.size() == n) append_selected(out.scalar_fields[name], values, indices);
  return out;
}

PointCloud concatenate(const PointCloud& a, const PointCloud& b) {
  const std::size_t na = a.size(), nb = b.size();
  PointCloud out;
  out.positions = concat_attribute(a.positions, na, b.positions, nb);
  out.normals = concat_attribute(a.normals, na, b.normals, nb);
  out.colors = concat_attribute(a.colors, na, b.colors, nb);
  out.intensities = concat_attribute(a.intensities, na, b.intensities, nb);
  out.labels = concat_attribute(a.labels, na, b.labels, nb);
  out.curvatures = concat_attribute(a.curvatures, na, b.curvatures, nb);
  auto merge_field = [&](const std::string& name) {
    static const std::vector<float> none;
    auto ia = a.scalar_fields.find(name);
    auto ib = b.scalar_fields.find(name);
    auto v = concat_attribute(ia == a.scalar_fields.end() ? none : ia->second, na,
                              ib == b.scalar_fields.end() ? none : ib->second, nb);
    if (!v.empty()) out.scalar_fields[name] = std::move(v);
  };
  for (const auto& kv : a.scalar_fields) merge_field(kv.first);
  for (const auto& kv : b.scalar_fields)
    if (!out.scalar_fields.count(kv.first)) merge_field(kv.first);
  return out;
}

AxisAlignedBox bounding_box(const PointCloud& cloud) {
  AxisAlignedBox box;
  for (const auto& p : cloud.positions) {
    if (!p.allFinite()) continue;
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
  return box;
}

std::vector<std::size_t> finite_indices(const PointCloud& cloud) {
  std::vector<std::size_t> idx;
  idx.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.positions[i].allFinite()) idx.push_back(i);
  return idx;
}

PointCloud remove_non_finite(const PointCloud& cloud) {
  auto idx = finite_indices(cloud);
  if (idx.size() == cloud.size()) return cloud;
  return select(cloud, idx);
}

std::vector<std::string> attribute_names(const PointCloud& cloud) {
  std::vector<std::string> names;
  if (!cloud.positions.empty()) names.push_back("positions");
  if (cloud.has_normals()) names.push_back("normals");
  if (cloud.has_colors()) names.push_back("colors");
  if (cloud.has_intensities()) names.push_back("intensities");
  if (cloud.has_labels()) names.push_back("labels");
  if (cloud.has_curvatures()) names.push_back("curvatures");
  for (const auto& kv : cloud.scalar_fields)
    if (cloud.has_scalar_field(kv.first)) names.push_back(kv.first);
  return names;
}

}  // namespace rpk
