// Crop box: points are moved into the box frame (T_box_cloud = T_cloud_box^-1) and tested against
// [min, max] per axis.
#include "rpk/features/crop.hpp"

#include <string>

#include "rpk/core/error.hpp"

namespace rpk {

CropResult crop_box(const PointCloud& cloud, const CropBoxSettings& s) {
  if (!s.min.allFinite() || !s.max.allFinite()) throw InvalidArgument("CropBoxSettings: min and max must be finite");
  for (int a = 0; a < 3; ++a)
    if (s.min[a] > s.max[a])
      throw InvalidArgument("CropBoxSettings: min > max on axis " + std::to_string(a) + " (" + std::to_string(s.min[a]) + " > " +
                            std::to_string(s.max[a]) + ")");
  cloud.check_consistent();
  CropResult result;
  result.num_input = cloud.size();
  const Eigen::Isometry3f T_box_cloud = s.T_cloud_box.inverse().cast<float>();
  const bool identity = s.T_cloud_box.isApprox(Eigen::Isometry3d::Identity(), 0.0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.positions[i];
    if (!p.allFinite()) {
      ++result.num_non_finite;
      continue;
    }
    const Eigen::Vector3f q = identity ? p : Eigen::Vector3f(T_box_cloud * p);
    const bool inside = (q.array() >= s.min.array()).all() && (q.array() <= s.max.array()).all();
    if (inside != s.invert) result.kept_indices.push_back(i);
  }
  result.cloud = select(cloud, result.kept_indices);
  return result;
}

}  // namespace rpk
