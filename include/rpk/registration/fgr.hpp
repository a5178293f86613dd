#pragma once
// Fast Global Registration (Zhou, Park & Koltun 2016, ECCV): the scaled Geman-McClure penalty
// rho(x) = mu x^2 / (mu + x^2) optimized through its Black-Rangarajan line process
// l = (mu / (mu + x^2))^2 (Eq. (6)), one Gauss-Newton step on the 6-DoF pose per iteration, with
// graduated non-convexity: mu starts at the squared scene diameter and is divided by `division_factor`
// every 4 iterations until it reaches max_correspondence_distance^2. Correspondences first pass the
// tuple test (Sec. 3.1): random triples whose edge lengths agree within tuple_scale.
#include <cstdint>

#include "rpk/registration/correspondences.hpp"

namespace rpk::registration {

struct FgrSettings {
  double max_correspondence_distance = 0.025;  ///< [m] final mu = this^2, and the fitness gate
  double division_factor = 1.4;   ///< mu /= factor every 4 iterations
  int max_iterations = 64;
  bool tuple_test = true;
  double tuple_scale = 0.95;      ///< edge-length agreement for the tuple test
  int max_tuples = 1000;          ///< tuples accepted at most (x 100 draws at most)
  int min_correspondences = 6;
  std::uint64_t seed = 42;
  int num_threads = 0;
};

/// Throws InvalidArgument on empty clouds, out-of-range indices or bad settings.
GlobalRegistrationResult fgr_registration(const PointCloud& source, const PointCloud& target,
                                          const std::vector<Correspondence>& correspondences, const FgrSettings& settings = {});

}  // namespace rpk::registration
