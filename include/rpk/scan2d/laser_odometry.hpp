#pragma once
// 2D laser odometry: chains pairwise scan matches (scan-to-keyframe, or scan-to-local-map over a sliding
// window of recent keyframes) into a trajectory, with wheel odometry as the prior and the fallback.
#include <cstddef>
#include <deque>
#include <memory>
#include <vector>

#include "rpk/core/progress.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/scan2d/scan_matcher.hpp"

namespace rpk::scan2d {

enum class MotionPrior {
  odometry,           ///< wheel odometry delta between the scans (identity when a scan has no odometry)
  constant_velocity,  ///< the last estimated motion repeated
  none,               ///< identity
};

struct LaserOdometrySettings {
  ScanMatchSettings match;
  MotionPrior prior = MotionPrior::odometry;
  bool local_map = false;              ///< ICP against the last local_map_keyframes keyframes, not just the last one
  std::size_t local_map_keyframes = 5;
  double keyframe_distance = 0.1;      ///< [m] a new keyframe after this much motion (0 = every scan)
  double keyframe_angle_deg = 5.0;     ///< [deg] ... or this much rotation
};

struct LaserOdometryStep {
  double timestamp = 0.0;  ///< [s]
  SE2 pose;                ///< T_world_robot
  bool keyframe = false;
  double time_ms = 0.0;    ///< [ms] this scan's features + matching + keyframe upkeep
  ScanMatchResult match;
};

class LaserOdometry2D {
 public:
  explicit LaserOdometry2D(const LaserOdometrySettings& settings = {});
  ~LaserOdometry2D();
  /// Process the next scan (in time order) and return its pose.
  LaserOdometryStep add_scan(const LaserScan2D& scan);
  const LaserOdometrySettings& settings() const { return settings_; }

 private:
  struct Keyframe;
  void make_keyframe(ScanFeatures features, const SE2& pose);
  LaserOdometrySettings settings_;
  std::deque<Keyframe> keyframes_;
  std::unique_ptr<registration::Icp2dTarget> target_;  // ICP target in the last keyframe's frame
  bool started_ = false;
  SE2 last_pose_, previous_motion_;
  std::optional<SE2> last_odometry_;
};

struct LaserOdometryResult {
  std::vector<LaserOdometryStep> steps;  ///< one per input scan
  std::size_t fallbacks = 0;             ///< steps with fell_back
  std::size_t keyframes = 0;
  double median_match_ms = 0.0;          ///< [ms] median time per scan match
  double mean_match_ms = 0.0;            ///< [ms]
  double total_seconds = 0.0;            ///< [s] including feature extraction
};

/// Run the odometry over all scans.
LaserOdometryResult run_laser_odometry(const std::vector<LaserScan2D>& scans, const LaserOdometrySettings& settings = {},
                                       const ProgressCallback& progress = {});

}  // namespace rpk::scan2d
