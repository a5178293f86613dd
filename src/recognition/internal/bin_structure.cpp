// Bin structure removal (see bin_structure.hpp): sequential RANSAC planes over the points not yet
// removed or kept, connected components of each plane's inliers by a k-d tree radius search, removal of
// the components larger than a part. Shared by detect_vector_pairs and detect_ppf.
#include "bin_structure.hpp"
#include <cmath>
#include "rpk/core/random.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition::internal {

BinStructureResult remove_bin_structure(const PointCloud& scene, const BinStructureSettings& s) {
  BinStructureResult out;
  std::vector<char> removed(scene.size(), 0), tried(scene.size(), 0);
  if (scene.size() >= 10) {
    Rng rng(s.seed);
    const float gate = s.plane_distance;
    const KdTree tree = build_kd_tree(scene);
    std::vector<Neighbor> nb;
    for (int plane = 0; plane < s.max_planes; ++plane) {
      std::vector<std::size_t> pool;
      for (std::size_t i = 0; i < scene.size(); ++i)
        if (!removed[i] && !tried[i]) pool.push_back(i);
      if (pool.size() < 10) break;
      std::size_t best = 0;
      Vector3f best_n = Vector3f::UnitZ();
      float best_d = 0.0f;
      for (int it = 0; it < s.ransac_iterations; ++it) {
        const auto id = rng.sample_indices(pool.size(), 3);
        const Vector3f a = scene.positions[pool[id[0]]], b = scene.positions[pool[id[1]]], c = scene.positions[pool[id[2]]];
        Vector3f n = (b - a).cross(c - a);
        if (n.norm() < 1e-12f) continue;
        n.normalize();
        const float d = -n.dot(a);
        std::size_t cnt = 0;
        for (std::size_t i : pool) cnt += std::abs(n.dot(scene.positions[i]) + d) <= gate;
        if (cnt > best) {
          best = cnt;
          best_n = n;
          best_d = d;
        }
      }
      if (double(best) < s.min_fraction * double(scene.size())) break;
      std::vector<char> inlier(scene.size(), 0);
      for (std::size_t i : pool) inlier[i] = std::abs(best_n.dot(scene.positions[i]) + best_d) <= gate;
      // Connected components of the inliers; large ones are bin structure, the rest is not tried again.
      std::vector<char> seen(scene.size(), 0);
      bool any = false;
      for (std::size_t i : pool) {
        if (!inlier[i] || seen[i]) continue;
        std::vector<std::size_t> comp{i}, stack{i};
        seen[i] = 1;
        while (!stack.empty()) {
          const std::size_t k = stack.back();
          stack.pop_back();
          tree.radius(scene.positions[k], s.connect_gap, nb);
          for (const auto& x : nb)
            if (inlier[x.index] && !seen[x.index]) {
              seen[x.index] = 1;
              stack.push_back(x.index);
              comp.push_back(x.index);
            }
        }
        Vector3f lo = scene.positions[comp[0]], hi = lo;
        for (std::size_t k : comp) {
          lo = lo.cwiseMin(scene.positions[k]);
          hi = hi.cwiseMax(scene.positions[k]);
        }
        if (double((hi - lo).norm()) > s.min_extent) {
          for (std::size_t k : comp) removed[k] = 1;
          out.removed += comp.size();
          any = true;
        } else {
          for (std::size_t k : comp) tried[k] = 1;
        }
      }
      if (!any && best < 10) break;
    }
  }
  for (std::size_t i = 0; i < scene.size(); ++i)
    if (!removed[i]) out.keep.push_back(i);
  return out;
}

}  // namespace rpk::recognition::internal
