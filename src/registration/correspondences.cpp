// Descriptor-space nearest neighbours (a nanoflann k-d tree over the 33-D FPFH vectors, private to this
// file) with the mutual filter, and the fitness / rmse score of an alignment.
#include "rpk/registration/correspondences.hpp"

#include <cmath>

#include <nanoflann.hpp>

#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::registration {
namespace {

bool is_zero(const FpfhDescriptor& d) {
  for (float x : d)
    if (x != 0.0f) return false;
  return true;
}

/// nanoflann dataset adaptor over the non-empty descriptors.
struct DescriptorSet {
  const std::vector<FpfhDescriptor>* descriptors = nullptr;
  std::vector<std::uint32_t> ids;
  std::size_t kdtree_get_point_count() const { return ids.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*descriptors)[ids[i]][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

using DescriptorTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Adaptor<float, DescriptorSet>, DescriptorSet, 33, std::uint32_t>;

DescriptorSet make_set(const std::vector<FpfhDescriptor>& d) {
  DescriptorSet s;
  s.descriptors = &d;
  s.ids.reserve(d.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    if (!is_zero(d[i])) s.ids.push_back(std::uint32_t(i));
  return s;
}

/// Nearest neighbour (original index) of each non-empty query; -1 for empty ones.
std::vector<std::int64_t> nearest_all(const std::vector<FpfhDescriptor>& queries, const DescriptorSet& set, const DescriptorTree& tree,
                                      std::vector<float>* distances, int num_threads) {
  std::vector<std::int64_t> nn(queries.size(), -1);
  if (distances) distances->assign(queries.size(), 0.0f);
  parallel_for(
      queries.size(),
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
          if (is_zero(queries[i])) continue;
          std::uint32_t idx = 0;
          float d2 = 0.0f;
          if (tree.knnSearch(queries[i].data(), 1, &idx, &d2) == 1) {
            nn[i] = set.ids[idx];
            if (distances) (*distances)[i] = std::sqrt(d2);
          }
        }
      },
      {num_threads, 256});
  return nn;
}

}  // namespace

std::vector<Correspondence> match_features(const std::vector<FpfhDescriptor>& source, const std::vector<FpfhDescriptor>& target,
                                           const FeatureMatchSettings& settings) {
  if (source.empty() || target.empty()) throw InvalidArgument("match_features: a descriptor set is empty");
  const DescriptorSet tset = make_set(target);
  std::vector<Correspondence> out;
  if (tset.ids.empty()) return out;
  const DescriptorTree ttree(33, tset, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  std::vector<float> dist;
  const auto s2t = nearest_all(source, tset, ttree, &dist, settings.num_threads);
  std::vector<std::int64_t> t2s;
  if (settings.mutual) {
    const DescriptorSet sset = make_set(source);
    if (sset.ids.empty()) return out;
    const DescriptorTree stree(33, sset, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    t2s = nearest_all(target, sset, stree, nullptr, settings.num_threads);
  }
  for (std::size_t i = 0; i < source.size(); ++i) {
    if (s2t[i] < 0) continue;
    if (settings.mutual && t2s[std::size_t(s2t[i])] != std::int64_t(i)) continue;
    out.push_back({std::uint32_t(i), std::uint32_t(s2t[i]), dist[i]});
  }
  return out;
}

AlignmentScore evaluate_alignment(const PointCloud& source, const PointCloud& target, const Isometry3d& T, double max_distance,
                                  int num_threads) {
  if (source.empty() || target.empty()) throw InvalidArgument("evaluate_alignment: a cloud is empty");
  const KdTree tree(target.positions, KdTreeSettings{16, num_threads});
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  const float gate2 = float(max_distance * max_distance);
  struct Acc {
    std::size_t n = 0;
    double d2 = 0.0;
  };
  const Acc acc = parallel_reduce(
      source.size(), Acc{},
      [&](std::size_t b, std::size_t e) {
        Acc a;
        Neighbor nb{};
        for (std::size_t i = b; i < e; ++i) {
          if (!source.positions[i].allFinite()) continue;
          if (tree.nearest(R * source.positions[i] + t, nb) && nb.squared_distance <= gate2) {
            ++a.n;
            a.d2 += nb.squared_distance;
          }
        }
        return a;
      },
      [](Acc x, const Acc& y) {
        x.n += y.n;
        x.d2 += y.d2;
        return x;
      },
      {num_threads, 1024});
  AlignmentScore s;
  s.num_inliers = acc.n;
  s.fitness = double(acc.n) / double(source.size());
  s.rmse = acc.n ? std::sqrt(acc.d2 / double(acc.n)) : 0.0;
  return s;
}

}  // namespace rpk::registration
