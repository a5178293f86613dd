// Stanford range-scan alignment (.conf) reader (see range_scan_conf.hpp).
#include "rpk/io/range_scan_conf.hpp"

#include <fstream>
#include <sstream>

#include "rpk/core/error.hpp"

namespace rpk::io {

std::map<std::string, Isometry3d> read_range_scan_conf(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path, "cannot open the range-scan alignment file");
  std::map<std::string, Isometry3d> poses;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    std::istringstream ls(line);
    std::string kind, name;
    if (!(ls >> kind) || kind != "bmesh") continue;
    double tx, ty, tz, qx, qy, qz, qw;
    if (!(ls >> name >> tx >> ty >> tz >> qx >> qy >> qz >> qw))
      throw ParseError(path, number, "expected 'bmesh FILE tx ty tz qx qy qz qw'");
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    if (!(q.norm() > 1e-12)) throw ParseError(path, number, "zero quaternion for '" + name + "'");
    Isometry3d T = Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix().transpose();
    T.translation() = Eigen::Vector3d(tx, ty, tz);
    poses[name] = T;
  }
  return poses;
}

Isometry3d range_scan_pose(const std::filesystem::path& conf, const std::string& scan_file) {
  const auto poses = read_range_scan_conf(conf);
  const auto it = poses.find(scan_file);
  if (it == poses.end()) throw ParseError(conf, 0, "no 'bmesh " + scan_file + "' line");
  return it->second;
}

}  // namespace rpk::io
