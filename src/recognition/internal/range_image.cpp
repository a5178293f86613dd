// Range image of a scene from the sensor (range_image.hpp).
#include "recognition/internal/range_image.hpp"

#include <algorithm>
#include <limits>
#include "rpk/core/error.hpp"

namespace rpk::recognition::internal {

float median_spacing(const PointCloud& cloud, const KdTree& tree) {
  if (cloud.size() < 2) return 0.0f;
  std::vector<float> nn;
  for (std::size_t i = 0; i < cloud.size(); i += std::max<std::size_t>(1, cloud.size() / 300)) {
    const auto k = tree.knn(cloud.positions[i], 2);
    if (k.size() == 2) nn.push_back(std::sqrt(k[1].squared_distance));
  }
  if (nn.empty()) return 0.0f;
  std::nth_element(nn.begin(), nn.begin() + long(nn.size() / 2), nn.end());
  return nn[nn.size() / 2];
}

RangeImage make_range_image(const PointCloud& scene, const PointCloud* background, const Vector3f& sensor, double pixel_size,
                            double& spacing_out) {
  RangeImage img;
  img.origin = sensor;
  std::vector<const PointCloud*> clouds{&scene};
  if (background && !background->empty()) clouds.push_back(background);
  Vector3f c = Vector3f::Zero();
  std::size_t total = 0;
  for (const PointCloud* cloud : clouds) {
    for (const auto& p : cloud->positions) c += p;
    total += cloud->size();
  }
  c /= float(total);
  Vector3f z = c - sensor;
  if (z.norm() < 1e-12f) z = -Vector3f::UnitZ();
  z.normalize();
  Vector3f x = std::abs(z.x()) < 0.9f ? Vector3f::UnitX() : Vector3f::UnitY();
  x = (x - z * z.dot(x)).normalized();
  const Vector3f y = z.cross(x);
  img.R_sensor_scene.row(0) = x.transpose();
  img.R_sensor_scene.row(1) = y.transpose();
  img.R_sensor_scene.row(2) = z.transpose();
  // Median depth and point spacing set the focal length so one pixel is about one point.
  std::vector<float> depths;
  for (const PointCloud* cloud : clouds)
    for (std::size_t i = 0; i < cloud->size(); i += std::max<std::size_t>(1, total / 500))
      depths.push_back(z.dot(cloud->positions[i] - sensor));
  std::nth_element(depths.begin(), depths.begin() + long(depths.size() / 2), depths.end());
  const float median_depth = std::max(1e-6f, depths[depths.size() / 2]);
  double spacing = pixel_size;
  if (!(spacing > 0.0)) {
    const float nn = median_spacing(scene, KdTree(scene.positions));
    spacing = nn > 0.0f ? std::max(1e-9, double(nn)) : 1e-3;
    spacing *= 1.2;  // a little coarser than the points so the image has few holes
  }
  spacing_out = spacing;
  img.f = float(median_depth / spacing);
  float umin = 1e30f, umax = -1e30f, vmin = 1e30f, vmax = -1e30f;
  for (const PointCloud* cloud : clouds)
    for (const auto& p : cloud->positions) {
      const Vector3f q = img.R_sensor_scene * (p - sensor);
      if (!(q.z() > 0.0f)) continue;
      umin = std::min(umin, img.f * q.x() / q.z());
      umax = std::max(umax, img.f * q.x() / q.z());
      vmin = std::min(vmin, img.f * q.y() / q.z());
      vmax = std::max(vmax, img.f * q.y() / q.z());
    }
  if (umin > umax) throw InvalidArgument("verify_hypotheses: no scene point in front of the sensor position");
  const float margin = 4.0f;
  img.cx = -umin + margin;
  img.cy = -vmin + margin;
  img.width = std::min(4000, int(umax - umin + 2 * margin) + 1);
  img.height = std::min(4000, int(vmax - vmin + 2 * margin) + 1);
  img.depth.assign(std::size_t(img.width) * std::size_t(img.height), std::numeric_limits<float>::infinity());
  img.background.assign(img.depth.size(), 0);
  auto draw = [&](const PointCloud& cloud, char is_background) {
    for (const auto& p : cloud.positions) {
      int px;
      float d;
      if (img.project(p, px, d) && d < img.depth[std::size_t(px)]) {
        img.depth[std::size_t(px)] = d;
        img.background[std::size_t(px)] = is_background;
      }
    }
  };
  draw(scene, 0);
  if (background) draw(*background, 1);
  return img;
}

}  // namespace rpk::recognition::internal
