#pragma once
// Trajectory files: TUM RGB-D (`timestamp tx ty tz qx qy qz qw`, Sturm et al., IROS 2012), KITTI odometry
// poses (a 3x4 row-major [R | t] per line, Geiger et al., CVPR 2012) and the Redwood / Open3D `.log`
// format (Choi et al., CVPR 2015: three integers, then a 4x4 row-major matrix, per frame).
//
// Readers throw IoError (missing file, a directory) or ParseError naming the file, the line and what was
// expected. Out-of-order timestamps: the readers sort the poses stably by time (Trajectory promises
// sorted poses; some tools write unsorted files) unless `require_sorted` asks for a ParseError instead.
// Writers go through AtomicFile, so a failed write leaves no partial file behind.
#include <filesystem>
#include <string>
#include <vector>

#include "rpk/core/trajectory.hpp"

namespace rpk::io {

enum class TrajectoryFormat {
  tum,          ///< `t tx ty tz qx qy qz qw` per line, '#' comments
  kitti,        ///< 12 numbers per line (3x4 row-major), no timestamps
  redwood_log,  ///< `id id n` then 4 rows of 4 numbers per frame (read only)
};

/// "tum", "kitti", "log" / "redwood" -> format; throws InvalidArgument naming the accepted names.
TrajectoryFormat trajectory_format_from_name(const std::string& name);

struct TrajectoryReadSettings {
  bool require_sorted = false;      ///< throw ParseError on a timestamp smaller than the previous one instead of sorting
  double rotation_tolerance = 1e-3; ///< KITTI / log: max deviation of R^T R from I before the file is rejected
};

/// TUM trajectory. Blank lines and lines starting with '#' are skipped. Quaternions are normalized;
/// a quaternion of (near) zero or non-finite norm is a ParseError.
Trajectory read_tum_trajectory(const std::filesystem::path& path, const TrajectoryReadSettings& settings = {});
/// Writes `# timestamp tx ty tz qx qy qz qw` then one line per pose; numbers in the shortest form that
/// reads back to the same double (so 1305031102.175304 stays 1305031102.175304).
void write_tum_trajectory(const std::filesystem::path& path, const Trajectory& trajectory);

/// KITTI poses. Timestamps are the line index (0, 1, 2, ...) unless `times_path` (KITTI's times.txt:
/// one timestamp [s] per line) is given, which must then hold exactly one time per pose.
Trajectory read_kitti_trajectory(const std::filesystem::path& path, const std::filesystem::path& times_path = {},
                                 const TrajectoryReadSettings& settings = {});
/// Writes the 3x4 matrices only (KITTI files carry no timestamps).
void write_kitti_trajectory(const std::filesystem::path& path, const Trajectory& trajectory);

/// One block of a Redwood `.log` file.
struct RedwoodLogEntry {
  int id0 = 0;  ///< trajectory.log: frame index; odometry.log: source frame
  int id1 = 0;  ///< trajectory.log: frame index; odometry.log: target frame
  int id2 = 0;  ///< trajectory.log: frame index + 1 (or frame count); odometry.log: frame count
  Isometry3d pose = Isometry3d::Identity();
};
std::vector<RedwoodLogEntry> read_redwood_log(const std::filesystem::path& path, const TrajectoryReadSettings& settings = {});
/// The `.log` blocks as a trajectory; timestamp = block index (the file has no times).
Trajectory read_redwood_log_trajectory(const std::filesystem::path& path, const TrajectoryReadSettings& settings = {});

/// Dispatch on `format` (KITTI without a times file, timestamps = line index).
Trajectory read_trajectory(const std::filesystem::path& path, TrajectoryFormat format,
                           const TrajectoryReadSettings& settings = {});

}  // namespace rpk::io
