#pragma once
// Directional line endpoints and their matching (the scan-matching method of seed 004: "laser scan
// matching based on directional endpoints"): every segment gives two endpoints, each carrying the unit
// direction of its segment pointing into the segment; endpoints of two scans are matched under a
// distance constraint and an angular constraint on the directions, and the relative pose follows from a
// RANSAC over pairs of matches with a closed-form least-squares refit on the inliers.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "rpk/core/transforms.hpp"
#include "rpk/scan2d/line_extraction.hpp"

namespace rpk::scan2d {

struct DirectionalEndpoint {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();   ///< [m]
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  ///< unit, along the segment pointing into it
  std::size_t segment = 0;    ///< index of its segment
};

/// Two endpoints per segment (start then end).
std::vector<DirectionalEndpoint> directional_endpoints(const std::vector<LineSegment2D>& segments);

struct EndpointMatchSettings {
  double distance_constraint = 2.0;         ///< [m] candidates farther than this are rejected (paper: 2 m best)
  bool use_direction = true;                ///< false = plain endpoint matching (no direction gate)
  double angular_constraint_deg = 100.0;    ///< [deg] max direction difference (paper: 100 deg best)
  bool mutual = true;                       ///< keep only mutual nearest matches
};

struct EndpointMatch {
  std::size_t reference = 0;  ///< index into the reference endpoints
  std::size_t current = 0;    ///< index into the current endpoints
  double distance = 0.0;      ///< [m] after moving the current endpoint by the guess
};

/// Matches of `current` endpoints (moved by guess_T_ref_cur) to `reference` endpoints.
std::vector<EndpointMatch> match_endpoints(const std::vector<DirectionalEndpoint>& reference,
                                           const std::vector<DirectionalEndpoint>& current, const SE2& guess_T_ref_cur,
                                           const EndpointMatchSettings& settings = {});

struct PoseFromMatchesSettings {
  int ransac_iterations = 60;       ///< hypotheses from random pairs of matches
  double inlier_threshold = 0.25;   ///< [m] residual of an inlier match
  std::size_t min_inliers = 3;      ///< fewer: the estimate is rejected
  std::uint64_t seed = 7;           ///< RANSAC seed (deterministic)
};

struct PoseFromMatchesResult {
  SE2 T_ref_cur;
  bool success = false;
  std::size_t inliers = 0;
  double rmse = 0.0;             ///< [m] over inliers
};

/// Robust closed-form pose from endpoint matches: RANSAC over pairs, then least squares on all inliers.
PoseFromMatchesResult pose_from_endpoint_matches(const std::vector<DirectionalEndpoint>& reference,
                                                 const std::vector<DirectionalEndpoint>& current,
                                                 const std::vector<EndpointMatch>& matches,
                                                 const PoseFromMatchesSettings& settings = {});

}  // namespace rpk::scan2d
