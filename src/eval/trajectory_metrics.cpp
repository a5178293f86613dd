// ATE and RPE as in the TUM RGB-D benchmark tools (Sturm et al., IROS 2012, Sec. VI; definitions in
// docs/eval.md). Alignment: Umeyama (1991) via rpk::umeyama.
#include "rpk/eval/trajectory_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "rpk/core/error.hpp"

namespace rpk {

ErrorStatistics error_statistics(std::vector<double> values) {
  ErrorStatistics s;
  s.count = values.size();
  if (values.empty()) return s;
  double sum = 0.0, sum_sq = 0.0;
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
  }
  const double n = double(values.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0.0;
  for (double v : values) var += (v - s.mean) * (v - s.mean);  // two-pass: no cancellation
  s.std = std::sqrt(var / n);
  std::sort(values.begin(), values.end());
  s.min = values.front();
  s.max = values.back();
  const std::size_t mid = values.size() / 2;
  s.median = values.size() % 2 == 1 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
  return s;
}

TrajectoryAlignment trajectory_alignment_from_name(const std::string& name) {
  if (name == "none") return TrajectoryAlignment::none;
  if (name == "rigid" || name == "se3") return TrajectoryAlignment::rigid;
  if (name == "sim3") return TrajectoryAlignment::sim3;
  throw InvalidArgument("unknown alignment '" + name + "'; expected rigid, sim3 or none");
}

const char* to_string(TrajectoryAlignment alignment) {
  switch (alignment) {
    case TrajectoryAlignment::none: return "none";
    case TrajectoryAlignment::rigid: return "rigid";
    case TrajectoryAlignment::sim3: return "sim3";
  }
  return "?";
}

RpeDeltaUnit rpe_delta_unit_from_name(const std::string& name) {
  if (name == "frames" || name == "f") return RpeDeltaUnit::frames;
  if (name == "m" || name == "metres" || name == "meters") return RpeDeltaUnit::metres;
  if (name == "s" || name == "seconds") return RpeDeltaUnit::seconds;
  throw InvalidArgument("unknown RPE delta unit '" + name + "'; expected frames, m or s");
}

const char* to_string(RpeDeltaUnit unit) {
  switch (unit) {
    case RpeDeltaUnit::frames: return "frames";
    case RpeDeltaUnit::metres: return "m";
    case RpeDeltaUnit::seconds: return "s";
  }
  return "?";
}

namespace {
void require_inputs(const Trajectory& groundtruth, const Trajectory& estimate, double max_dt, const char* who) {
  if (groundtruth.empty()) throw InvalidArgument(std::string(who) + ": the ground-truth trajectory is empty");
  if (estimate.empty()) throw InvalidArgument(std::string(who) + ": the estimated trajectory is empty");
  if (!(max_dt >= 0) || !std::isfinite(max_dt)) throw InvalidArgument(std::string(who) + ": max_dt must be a finite value >= 0 [s]");
}
}  // namespace

AteResult absolute_trajectory_error(const Trajectory& groundtruth, const Trajectory& estimate, const AteSettings& settings) {
  require_inputs(groundtruth, estimate, settings.max_dt, "absolute_trajectory_error");
  AteResult r;
  r.groundtruth_poses = groundtruth.size();
  r.estimate_poses = estimate.size();
  r.pairs = associate_by_time(groundtruth, estimate, settings.max_dt);
  if (r.pairs.empty()) {
    r.failure = "no pose pair within max_dt = " + std::to_string(settings.max_dt) + " s (do the timestamps use the same clock?)";
    return r;
  }
  std::vector<Eigen::Vector3d> p_gt, p_est;
  p_gt.reserve(r.pairs.size());
  p_est.reserve(r.pairs.size());
  for (const auto& [i, j] : r.pairs) {
    p_gt.push_back(groundtruth[i].pose.translation());
    p_est.push_back(estimate[j].pose.translation());
  }
  if (settings.alignment != TrajectoryAlignment::none) {
    const bool with_scale = settings.alignment == TrajectoryAlignment::sim3;
    const auto S = umeyama(p_est, p_gt, with_scale);  // p_gt ~ s R p_est + t
    if (!S) {
      r.failure = std::to_string(r.pairs.size()) + " associated pose pairs are too few or degenerate (coincident / collinear " +
                  "positions) for " + to_string(settings.alignment) + " alignment";
      return r;
    }
    r.S_gt_est = *S;
  }
  r.translation_errors.reserve(r.pairs.size());
  for (std::size_t k = 0; k < p_gt.size(); ++k) r.translation_errors.push_back((p_gt[k] - r.S_gt_est.apply(p_est[k])).norm());
  r.translation = error_statistics(r.translation_errors);
  r.valid = true;
  return r;
}

RpeResult relative_pose_error(const Trajectory& groundtruth, const Trajectory& estimate, const RpeSettings& settings) {
  require_inputs(groundtruth, estimate, settings.max_dt, "relative_pose_error");
  if (!(settings.delta > 0) || !std::isfinite(settings.delta)) throw InvalidArgument("relative_pose_error: delta must be > 0");
  if (settings.unit == RpeDeltaUnit::frames && settings.delta != std::floor(settings.delta))
    throw InvalidArgument("relative_pose_error: a delta in frames must be a whole number, got " + std::to_string(settings.delta));
  RpeResult r;
  const auto pairs = associate_by_time(groundtruth, estimate, settings.max_dt);
  r.associated_poses = pairs.size();
  const std::size_t n = pairs.size();
  // Index of each associated pose along the delta axis: frame number, ground-truth path length or time.
  std::vector<double> axis(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& q = groundtruth[pairs[k].first];
    switch (settings.unit) {
      case RpeDeltaUnit::frames: axis[k] = double(k); break;
      case RpeDeltaUnit::seconds: axis[k] = q.timestamp; break;
      case RpeDeltaUnit::metres:
        axis[k] = k == 0 ? 0.0 : axis[k - 1] + (q.pose.translation() - groundtruth[pairs[k - 1].first].pose.translation()).norm();
        break;
    }
  }
  std::vector<double> trans, rot;
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // Partner: the first associated pose at least `delta` further along (axis is non-decreasing).
    if (j < i + 1) j = i + 1;
    while (j < n && axis[j] - axis[i] < settings.delta - 1e-9 * std::max(1.0, std::abs(settings.delta))) ++j;
    if (j >= n) break;
    const Isometry3d& Qi = groundtruth[pairs[i].first].pose;
    const Isometry3d& Qj = groundtruth[pairs[j].first].pose;
    const Isometry3d& Pi = estimate[pairs[i].second].pose;
    const Isometry3d& Pj = estimate[pairs[j].second].pose;
    const Isometry3d E = (Qi.inverse() * Qj).inverse() * (Pi.inverse() * Pj);  // Eq. (1)
    RelativePoseErrorPair e{i, j, E.translation().norm(), rotation_angle(E)};
    trans.push_back(e.translation);
    rot.push_back(e.rotation);
    r.errors.push_back(e);
  }
  if (r.errors.empty()) {
    r.failure = n == 0 ? "no pose pair within max_dt = " + std::to_string(settings.max_dt) + " s"
                       : "no two of the " + std::to_string(n) + " associated poses are delta = " + std::to_string(settings.delta) +
                             " " + to_string(settings.unit) + " apart";
    return r;
  }
  r.translation = error_statistics(std::move(trans));
  r.rotation = error_statistics(std::move(rot));
  r.valid = true;
  return r;
}

}  // namespace rpk
