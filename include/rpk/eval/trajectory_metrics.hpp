#pragma once
// Trajectory accuracy as defined by the TUM RGB-D benchmark (Sturm et al., "A Benchmark for the
// Evaluation of RGB-D SLAM Systems", IROS 2012, Sec. VI): absolute trajectory error (ATE) after a
// least-squares alignment of the estimate onto the ground truth (Horn 1987 / Umeyama 1991, optionally
// with scale for monocular estimates), and relative pose error (RPE) over a fixed frame or distance delta.
// Definitions and the published numbers we reproduce: docs/eval.md.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "rpk/core/trajectory.hpp"
#include "rpk/core/umeyama.hpp"

namespace rpk {

/// Summary of a list of non-negative errors (numpy conventions: population std, median of an even
/// count = mean of the two middle values).
struct ErrorStatistics {
  std::size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;  ///< population standard deviation (divides by count)
  double min = 0.0;
  double max = 0.0;
};
/// Statistics of `values`; all zero with count 0 for an empty list.
ErrorStatistics error_statistics(std::vector<double> values);

enum class TrajectoryAlignment {
  none,   ///< compare as given (same world frame)
  rigid,  ///< SE(3): rotation + translation (TUM evaluate_ate.py, RGB-D / stereo)
  sim3,   ///< Sim(3): rotation + translation + scale (monocular)
};
/// "none" / "rigid" (or "se3") / "sim3"; throws InvalidArgument naming the accepted names.
TrajectoryAlignment trajectory_alignment_from_name(const std::string& name);
const char* to_string(TrajectoryAlignment alignment);

struct AteSettings {
  double max_dt = 0.02;  ///< [s] max |t_gt - t_est| for an associated pose pair (TUM default)
  TrajectoryAlignment alignment = TrajectoryAlignment::rigid;
};

struct AteResult {
  /// False when the alignment could not be computed (fewer than 3 pairs, or the estimate's positions
  /// are degenerate: coincident / collinear); `failure` then says why and the statistics are empty.
  bool valid = false;
  std::string failure;
  std::size_t groundtruth_poses = 0;
  std::size_t estimate_poses = 0;
  /// (ground-truth index, estimate index) pairs associated by time, sorted by ground-truth time.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  /// p_gt ~ S p_est: the alignment applied to estimate positions (identity for `none`).
  SimilarityTransform3 S_gt_est;
  std::vector<double> translation_errors;  ///< [m] per pair: |p_gt - S p_est|
  ErrorStatistics translation;             ///< [m]
};

/// ATE: associate by time (as TUM's associate.py), align estimate positions onto ground truth
/// (Umeyama Eq. (40)-(42)), per-pair position error. Throws InvalidArgument if a trajectory is empty
/// or max_dt < 0. No pose pair within max_dt is reported as valid = false.
AteResult absolute_trajectory_error(const Trajectory& groundtruth, const Trajectory& estimate, const AteSettings& settings = {});

enum class RpeDeltaUnit {
  frames,   ///< delta counts associated pose pairs
  metres,   ///< delta is path length travelled along the ground truth [m]
  seconds,  ///< delta is elapsed ground-truth time [s]
};
/// "frames" (or "f") / "m" (or "metres", "meters") / "s" (or "seconds"); InvalidArgument otherwise.
RpeDeltaUnit rpe_delta_unit_from_name(const std::string& name);
const char* to_string(RpeDeltaUnit unit);

struct RpeSettings {
  double delta = 1.0;  ///< step between the two poses of a relative motion, in `unit`
  RpeDeltaUnit unit = RpeDeltaUnit::frames;
  double max_dt = 0.02;  ///< [s] max |t_gt - t_est| when associating the trajectories
};

struct RelativePoseErrorPair {
  std::size_t first = 0;   ///< index into AteResult-style pairs (associated pose list)
  std::size_t second = 0;
  double translation = 0.0;  ///< [m] |trans(E)|
  double rotation = 0.0;     ///< [rad] angle(E)
};

struct RpeResult {
  bool valid = false;  ///< false when no pose pair is `delta` apart; `failure` says why
  std::string failure;
  std::size_t associated_poses = 0;
  std::vector<RelativePoseErrorPair> errors;
  ErrorStatistics translation;  ///< [m]
  ErrorStatistics rotation;     ///< [rad]
};

/// RPE (Sturm et al. 2012, Eq. (1)-(2)): for associated poses Q (ground truth) and P (estimate) and each
/// i with a partner j = i + delta, E_i = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j); translational error |trans(E_i)|,
/// rotational error angle(E_i). No alignment is needed (relative motions are frame-independent).
RpeResult relative_pose_error(const Trajectory& groundtruth, const Trajectory& estimate, const RpeSettings& settings = {});

}  // namespace rpk
