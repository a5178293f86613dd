// Random (seeded, without replacement) and uniform (every k-th finite point) subsampling.
#include "rpk/features/subsample.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"

namespace rpk {

SubsampleResult random_subsample(const PointCloud& cloud, const RandomSubsampleSettings& s) {
  if (s.count == 0 && !(s.fraction > 0.0 && s.fraction <= 1.0))
    throw InvalidArgument("RandomSubsampleSettings: set count > 0 or fraction in (0, 1], got count 0 and fraction " +
                          std::to_string(s.fraction));
  cloud.check_consistent();
  SubsampleResult result;
  result.num_input = cloud.size();
  const std::vector<std::size_t> finite = finite_indices(cloud);
  result.num_non_finite = cloud.size() - finite.size();
  const std::size_t want = s.count > 0 ? std::min(s.count, finite.size())
                                       : std::size_t(std::llround(s.fraction * double(finite.size())));
  Rng rng(s.seed);
  std::vector<std::size_t> pick = rng.sample_indices(finite.size(), want);
  std::sort(pick.begin(), pick.end());
  result.kept_indices.reserve(pick.size());
  for (std::size_t j : pick) result.kept_indices.push_back(finite[j]);
  result.cloud = select(cloud, result.kept_indices);
  return result;
}

SubsampleResult uniform_subsample(const PointCloud& cloud, const UniformSubsampleSettings& s) {
  if (s.every == 0) throw InvalidArgument("UniformSubsampleSettings.every must be >= 1");
  cloud.check_consistent();
  SubsampleResult result;
  result.num_input = cloud.size();
  const std::vector<std::size_t> finite = finite_indices(cloud);
  result.num_non_finite = cloud.size() - finite.size();
  for (std::size_t j = 0; j < finite.size(); j += s.every) result.kept_indices.push_back(finite[j]);
  result.cloud = select(cloud, result.kept_indices);
  return result;
}

}  // namespace rpk
