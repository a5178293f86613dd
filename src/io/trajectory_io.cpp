// TUM, KITTI and Redwood `.log` trajectory files (formats described in rpk/io/trajectory_io.hpp).
#include "rpk/io/trajectory_io.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "io/internal/text_lines.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"

namespace rpk::io {

using internal::format_double;
using internal::is_blank_or_comment;
using internal::parse_double;
using internal::split_fields;

namespace {

std::string column_count_message(std::size_t expected, std::size_t got, const char* layout) {
  return "expected " + std::to_string(expected) + " columns (" + layout + "), got " + std::to_string(got);
}

/// Sorts by time (stable, so equal stamps keep file order) or, with require_sorted, names the first
/// line whose timestamp goes backwards.
void sort_or_reject(Trajectory& trajectory, const std::vector<std::size_t>& line_numbers, const std::filesystem::path& path,
                    const TrajectoryReadSettings& settings) {
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    if (trajectory[i].timestamp >= trajectory[i - 1].timestamp) continue;
    if (settings.require_sorted)
      throw ParseError(path, line_numbers[i],
                       "timestamp " + format_double(trajectory[i].timestamp) + " is smaller than the previous one (" +
                           format_double(trajectory[i - 1].timestamp) + "); expected increasing timestamps");
    std::stable_sort(trajectory.begin(), trajectory.end(),
                     [](const StampedPose& a, const StampedPose& b) { return a.timestamp < b.timestamp; });
    return;
  }
}

/// Rigid transform from a parsed 3x4 / 4x4 block; rotation checked against `tol`, then re-orthonormalized
/// so that text rounding (KITTI writes 6-7 digits) does not leak into later products.
Isometry3d isometry_from_rows(const Eigen::Matrix4d& M, const std::filesystem::path& path, std::size_t line, double tol) {
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double deviation = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(deviation <= tol) || R.determinant() < 0)
    throw ParseError(path, line,
                     "expected a rotation matrix (orthonormal, det +1); |R^T R - I| = " + format_double(deviation) +
                         ", det = " + format_double(R.determinant()));
  Isometry3d T = Isometry3d::Identity();
  T.linear() = R;
  T.translation() = M.topRightCorner<3, 1>();
  return orthonormalized(T);
}

void write_matrix_row(std::ostream& out, const Isometry3d& T, int row, bool last_in_line) {
  const Eigen::Matrix4d M = T.matrix();
  for (int c = 0; c < 4; ++c) {
    out << format_double(M(row, c));
    if (c < 3 || !last_in_line) out << ' ';
  }
}

}  // namespace

TrajectoryFormat trajectory_format_from_name(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::tum;
  if (name == "kitti") return TrajectoryFormat::kitti;
  if (name == "log" || name == "redwood") return TrajectoryFormat::redwood_log;
  throw InvalidArgument("unknown trajectory format '" + name + "'; expected tum, kitti or log");
}

Trajectory read_tum_trajectory(const std::filesystem::path& path, const TrajectoryReadSettings& settings) {
  auto in = internal::open_text_file(path);
  Trajectory trajectory;
  std::vector<std::size_t> line_numbers;
  std::string line;
  std::size_t line_number = 0;
  static constexpr std::array<const char*, 8> names = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  while (std::getline(in, line)) {
    ++line_number;
    const auto fields = split_fields(line);
    if (is_blank_or_comment(fields)) continue;
    if (fields.size() != 8) throw ParseError(path, line_number, column_count_message(8, fields.size(), "timestamp tx ty tz qx qy qz qw"));
    std::array<double, 8> v{};
    for (std::size_t k = 0; k < 8; ++k) v[k] = parse_double(fields[k], path, line_number, names[k]);
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // Eigen takes (w, x, y, z)
    const double norm = q.norm();
    if (!(norm > 1e-6))
      throw ParseError(path, line_number, "quaternion (qx qy qz qw) has norm " + format_double(norm) + "; expected a unit quaternion");
    trajectory.push_back({v[0], isometry_from_tq(Eigen::Vector3d(v[1], v[2], v[3]), q)});
    line_numbers.push_back(line_number);
  }
  if (in.bad()) throw IoError(path, "read error");
  sort_or_reject(trajectory, line_numbers, path, settings);
  return trajectory;
}

void write_tum_trajectory(const std::filesystem::path& path, const Trajectory& trajectory) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "# timestamp tx ty tz qx qy qz qw\n";
    for (const auto& p : trajectory) {
      if (!std::isfinite(p.timestamp) || !is_finite(p.pose))
        throw InvalidArgument("write_tum_trajectory: pose at timestamp " + format_double(p.timestamp) + " is not finite");
      Eigen::Quaterniond q(p.pose.rotation());
      q.normalize();
      const Eigen::Vector3d t = p.pose.translation();
      out << format_double(p.timestamp) << ' ' << format_double(t.x()) << ' ' << format_double(t.y()) << ' '
          << format_double(t.z()) << ' ' << format_double(q.x()) << ' ' << format_double(q.y()) << ' '
          << format_double(q.z()) << ' ' << format_double(q.w()) << '\n';
    }
  });
}

Trajectory read_kitti_trajectory(const std::filesystem::path& path, const std::filesystem::path& times_path,
                                 const TrajectoryReadSettings& settings) {
  auto in = internal::open_text_file(path);
  Trajectory trajectory;
  std::vector<std::size_t> line_numbers;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const auto fields = split_fields(line);
    if (is_blank_or_comment(fields)) continue;
    if (fields.size() != 12)
      throw ParseError(path, line_number, column_count_message(12, fields.size(), "3x4 row-major pose r11 r12 r13 tx ... r33 tz"));
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    for (int k = 0; k < 12; ++k) M(k / 4, k % 4) = parse_double(fields[std::size_t(k)], path, line_number, "a pose entry");
    trajectory.push_back({double(trajectory.size()), isometry_from_rows(M, path, line_number, settings.rotation_tolerance)});
    line_numbers.push_back(line_number);
  }
  if (in.bad()) throw IoError(path, "read error");
  if (!times_path.empty()) {
    auto times = internal::open_text_file(times_path);
    std::size_t index = 0;
    line_number = 0;
    while (std::getline(times, line)) {
      ++line_number;
      const auto fields = split_fields(line);
      if (is_blank_or_comment(fields)) continue;
      if (fields.size() != 1) throw ParseError(times_path, line_number, column_count_message(1, fields.size(), "timestamp"));
      if (index >= trajectory.size())
        throw ParseError(times_path, line_number,
                         "more timestamps than poses; expected " + std::to_string(trajectory.size()) + " (the pose count of " +
                             path.string() + ")");
      trajectory[index].timestamp = parse_double(fields[0], times_path, line_number, "timestamp");
      line_numbers[index] = line_number;
      ++index;
    }
    if (index != trajectory.size())
      throw ParseError(times_path, 0,
                       "holds " + std::to_string(index) + " timestamps; expected " + std::to_string(trajectory.size()) +
                           " (the pose count of " + path.string() + ")");
    sort_or_reject(trajectory, line_numbers, times_path, settings);
  }
  return trajectory;
}

void write_kitti_trajectory(const std::filesystem::path& path, const Trajectory& trajectory) {
  write_file_atomically(path, [&](std::ostream& out) {
    for (const auto& p : trajectory) {
      if (!is_finite(p.pose)) throw InvalidArgument("write_kitti_trajectory: a pose is not finite");
      for (int r = 0; r < 3; ++r) write_matrix_row(out, p.pose, r, r == 2);
      out << '\n';
    }
  });
}

std::vector<RedwoodLogEntry> read_redwood_log(const std::filesystem::path& path, const TrajectoryReadSettings& settings) {
  auto in = internal::open_text_file(path);
  std::vector<RedwoodLogEntry> entries;
  std::string line;
  std::size_t line_number = 0;
  // State machine: a header line (3 integers) followed by 4 matrix rows (4 numbers each).
  int row = -1;
  std::size_t header_line = 0;
  RedwoodLogEntry current;
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  static constexpr std::array<const char*, 4> row_names = {"row 1 of the 4x4 pose", "row 2 of the 4x4 pose",
                                                           "row 3 of the 4x4 pose", "row 4 of the 4x4 pose"};
  while (std::getline(in, line)) {
    ++line_number;
    const auto fields = split_fields(line);
    if (is_blank_or_comment(fields)) continue;
    if (row < 0) {
      if (fields.size() != 3) throw ParseError(path, line_number, column_count_message(3, fields.size(), "header 'id id n' of a .log block"));
      current.id0 = int(internal::parse_integer(fields[0], path, line_number, "the first header id"));
      current.id1 = int(internal::parse_integer(fields[1], path, line_number, "the second header id"));
      current.id2 = int(internal::parse_integer(fields[2], path, line_number, "the third header value"));
      header_line = line_number;
      row = 0;
      continue;
    }
    if (fields.size() != 4)
      throw ParseError(path, line_number, column_count_message(4, fields.size(), row_names[row]));
    for (int c = 0; c < 4; ++c) M(row, c) = parse_double(fields[std::size_t(c)], path, line_number, "a matrix entry");
    if (++row == 4) {
      const Eigen::RowVector4d last = M.row(3);
      if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6)
        throw ParseError(path, line_number, "expected the last matrix row to be '0 0 0 1'");
      current.pose = isometry_from_rows(M, path, line_number, settings.rotation_tolerance);
      entries.push_back(current);
      row = -1;
    }
  }
  if (in.bad()) throw IoError(path, "read error");
  if (row >= 0)
    throw ParseError(path, header_line, "block is truncated: expected 4 matrix rows after the header, got " + std::to_string(row));
  return entries;
}

Trajectory read_redwood_log_trajectory(const std::filesystem::path& path, const TrajectoryReadSettings& settings) {
  const auto entries = read_redwood_log(path, settings);
  Trajectory trajectory;
  trajectory.reserve(entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) trajectory.push_back({double(i), entries[i].pose});
  return trajectory;
}

Trajectory read_trajectory(const std::filesystem::path& path, TrajectoryFormat format, const TrajectoryReadSettings& settings) {
  switch (format) {
    case TrajectoryFormat::tum: return read_tum_trajectory(path, settings);
    case TrajectoryFormat::kitti: return read_kitti_trajectory(path, {}, settings);
    case TrajectoryFormat::redwood_log: return read_redwood_log_trajectory(path, settings);
  }
  throw InvalidArgument("read_trajectory: unknown format");
}

}  // namespace rpk::io
