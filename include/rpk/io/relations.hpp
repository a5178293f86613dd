#pragma once
// Freiburg SLAM benchmark relation files (Kuemmerle et al. 2009, "On measuring the accuracy of SLAM
// algorithms"): one relation per line, `t1 t2 x y z roll pitch yaw` = the pose of the robot at t2
// expressed in the robot frame at t1 (z, roll, pitch are 0 for 2D logs).
#include <cstddef>
#include <filesystem>
#include <vector>

#include "rpk/core/transforms.hpp"

namespace rpk::io {

struct Relation {
  double t1 = 0.0;  ///< [s]
  double t2 = 0.0;  ///< [s]
  double x = 0.0, y = 0.0, z = 0.0;              ///< [m]
  double roll = 0.0, pitch = 0.0, yaw = 0.0;     ///< [rad], R = Rz(yaw) Ry(pitch) Rx(roll)
  std::size_t line = 0;                          ///< 1-based line in the file (0 when not read)

  /// T_t1_t2 as an isometry.
  Isometry3d transform() const;
  /// The planar part (x, y, yaw).
  SE2 transform2d() const { return {x, y, yaw}; }
  static Relation from_transform(double t1, double t2, const Isometry3d& T_t1_t2);
};

/// Read a relation file; '#' comments and blank lines are skipped. Throws IoError / ParseError (file +
/// line) on missing files, wrong field counts or non-numeric fields.
std::vector<Relation> read_relations(const std::filesystem::path& path);

/// Write relations (atomically), timestamps and values in shortest round-trip form.
void write_relations(const std::filesystem::path& path, const std::vector<Relation>& relations);

}  // namespace rpk::io
