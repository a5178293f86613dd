#include "json_output.hpp"

#include <cstdio>

namespace rpk::cli {

void print_json(const nlohmann::json& j) { std::printf("%s\n", j.dump(2).c_str()); }

nlohmann::json cloud_summary_json(const PointCloud& cloud) {
  nlohmann::json j;
  j["points"] = cloud.size();
  j["attributes"] = attribute_names(cloud);
  j["organized"] = cloud.is_organized();
  if (cloud.is_organized()) {
    j["width"] = cloud.width;
    j["height"] = cloud.height;
  }
  const AxisAlignedBox box = bounding_box(cloud);
  if (!box.empty()) {
    j["bounds"] = {{"min", {box.min.x(), box.min.y(), box.min.z()}}, {"max", {box.max.x(), box.max.y(), box.max.z()}},
                   {"extent", {box.extent().x(), box.extent().y(), box.extent().z()}}};
  }
  return j;
}

nlohmann::json matrix_json(const Eigen::Matrix4d& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return rows;
}

}  // namespace rpk::cli
