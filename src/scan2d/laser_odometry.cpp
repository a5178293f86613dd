// 2D laser odometry: scan-to-keyframe or scan-to-local-map matching chained into a trajectory, wheel
// odometry as prior and fallback, keyframes selected by motion.
#include "rpk/scan2d/laser_odometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rpk/core/timer.hpp"

namespace rpk::scan2d {

struct LaserOdometry2D::Keyframe {
  ScanFeatures features;
  SE2 pose;  // T_world_robot
};

LaserOdometry2D::LaserOdometry2D(const LaserOdometrySettings& settings) : settings_(settings) {}
LaserOdometry2D::~LaserOdometry2D() = default;

void LaserOdometry2D::make_keyframe(ScanFeatures features, const SE2& pose) {
  keyframes_.push_back({std::move(features), pose});
  const std::size_t keep = settings_.local_map ? std::max<std::size_t>(1, settings_.local_map_keyframes) : 1;
  while (keyframes_.size() > keep) keyframes_.pop_front();
  const auto m = settings_.match.method;
  if (m != ScanMatchMethod::icp && m != ScanMatchMethod::directional_icp && m != ScanMatchMethod::directional_plicp) {
    target_.reset();
    return;
  }
  std::vector<Eigen::Vector2d> pts, nrm;
  const SE2 T_kf_world = keyframes_.back().pose.inverse();
  // Per keyframe (in beam order) before merging, so normals and interpolation never bridge two scans.
  for (const auto& kf : keyframes_) append_icp_target_points(kf.features.points.points, T_kf_world * kf.pose, settings_.match, pts, nrm);
  target_ = std::make_unique<registration::Icp2dTarget>(std::move(pts), std::move(nrm));
}

LaserOdometryStep LaserOdometry2D::add_scan(const LaserScan2D& scan) {
  const Timer timer;
  LaserOdometryStep step;
  step.timestamp = scan.timestamp;
  ScanFeatures features = compute_scan_features(scan, settings_.match);
  if (!started_) {
    started_ = true;
    step.pose = scan.odometry.value_or(SE2{});
    step.keyframe = true;
    make_keyframe(std::move(features), step.pose);
    last_pose_ = step.pose;
    last_odometry_ = scan.odometry;
    step.time_ms = timer.milliseconds();
    return step;
  }
  SE2 motion;
  switch (settings_.prior) {
    case MotionPrior::odometry:
      if (last_odometry_ && scan.odometry) motion = last_odometry_->inverse() * *scan.odometry;
      break;
    case MotionPrior::constant_velocity: motion = previous_motion_; break;
    case MotionPrior::none: break;
  }
  const SE2 predicted = last_pose_ * motion;
  const Keyframe& kf = keyframes_.back();
  const SE2 guess = kf.pose.inverse() * predicted;
  step.match = match_scans(kf.features, features, guess, settings_.match, target_.get());
  step.pose = kf.pose * step.match.T_ref_cur;
  previous_motion_ = last_pose_.inverse() * step.pose;
  last_pose_ = step.pose;
  last_odometry_ = scan.odometry;
  const SE2& rel = step.match.T_ref_cur;
  const bool moved = settings_.keyframe_distance <= 0.0 || std::hypot(rel.x, rel.y) >= settings_.keyframe_distance ||
                     std::abs(rel.theta) >= settings_.keyframe_angle_deg * std::numbers::pi / 180.0;
  if (moved && step.match.reason != FallbackReason::too_few_beams) {
    make_keyframe(std::move(features), step.pose);
    step.keyframe = true;
  }
  step.time_ms = timer.milliseconds();
  return step;
}

LaserOdometryResult run_laser_odometry(const std::vector<LaserScan2D>& scans, const LaserOdometrySettings& settings,
                                       const ProgressCallback& progress) {
  const Timer timer;
  LaserOdometryResult res;
  LaserOdometry2D odo(settings);
  res.steps.reserve(scans.size());
  std::vector<double> times;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    res.steps.push_back(odo.add_scan(scans[i]));
    const auto& s = res.steps.back();
    if (s.match.fell_back) ++res.fallbacks;
    if (s.keyframe) ++res.keyframes;
    if (i > 0) times.push_back(s.time_ms);
    if (progress && (i % 64 == 0 || i + 1 == scans.size())) progress(i + 1, scans.size());
  }
  if (!times.empty()) {
    double sum = 0.0;
    for (double t : times) sum += t;
    res.mean_match_ms = sum / double(times.size());
    std::nth_element(times.begin(), times.begin() + std::ptrdiff_t(times.size() / 2), times.end());
    res.median_match_ms = times[times.size() / 2];
  }
  res.total_seconds = timer.seconds();
  return res;
}

}  // namespace rpk::scan2d
