#pragma once
// Range image of a scene seen from the sensor, for hypothesis verification: a virtual pinhole looking at the
// scene's centroid, one pixel about one scene point, the nearest point's depth at each pixel.
#include <cmath>
#include <vector>
#include "rpk/core/point_cloud.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition::internal {

struct RangeImage {
  Eigen::Matrix3f R_sensor_scene;  // rows: sensor axes in scene coordinates
  Vector3f origin;
  float f = 1.0f, cx = 0.0f, cy = 0.0f;
  int width = 0, height = 0;
  std::vector<float> depth;  // +inf where no scene point
  std::vector<char> background;  // the nearest surface at the pixel is background (bin floor, walls)

  bool project(const Vector3f& p, int& pixel, float& z) const {
    float u, v;
    if (!project(p, u, v, z)) return false;
    const int iu = int(std::floor(u)), iv = int(std::floor(v));
    if (iu < 0 || iv < 0 || iu >= width || iv >= height) return false;
    pixel = iv * width + iu;
    return true;
  }
  // The scene point at the centre of pixel `px`, depth z.
  Vector3f unproject(int px, float z) const {
    const float u = float(px % width) + 0.5f, v = float(px / width) + 0.5f;
    return origin + R_sensor_scene.transpose() * Vector3f((u - cx) / f * z, (v - cy) / f * z, z);
  }
  // Continuous image coordinates and depth; false behind the sensor.
  bool project(const Vector3f& p, float& u, float& v, float& z) const {
    const Vector3f q = R_sensor_scene * (p - origin);
    if (!(q.z() > 0.0f)) return false;
    u = f * q.x() / q.z() + cx;
    v = f * q.y() / q.z() + cy;
    z = q.z();
    return true;
  }
};

/// Median distance from a point to its nearest other point, over about 300 evenly strided points.
float median_spacing(const PointCloud& cloud, const KdTree& tree);

/// Depth of the nearest of the scene and background points at each pixel (background may be null); the image
/// looks at and spans both. pixel_size 0: 1.2 x the scene's median point spacing; the size used goes to
/// spacing_out. Throws InvalidArgument when no point lies in front of the sensor.
RangeImage make_range_image(const PointCloud& scene, const PointCloud* background, const Vector3f& sensor, double pixel_size,
                            double& spacing_out);

}  // namespace rpk::recognition::internal
