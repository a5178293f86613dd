#pragma once
// KdTree: exact nearest-neighbour search over a 3D or 2D point set (rpk's own sliding-midpoint tree
// behind a pimpl, src/search/kd_tree.cpp).
// The tree copies the points it indexes, so it owns its data and outlives the source cloud safely.
// Non-finite points (NaN / Inf) are kept in points() so indices stay aligned with the input, but they
// are not indexed and are never returned. Ties in distance are broken by the smaller index, so every
// query has exactly one answer (the k smallest (squared_distance, index) pairs).
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "rpk/core/parallel.hpp"
#include "rpk/core/point_cloud.hpp"

namespace rpk {

/// One neighbour: index into the indexed set and squared Euclidean distance.
struct Neighbor {
  std::uint32_t index;
  float squared_distance;
};

/// Neighbour lists of a batch of queries in CSR form: neighbours of query q are
/// indices[offsets[q] .. offsets[q+1]), sorted by increasing distance.
struct NeighborLists {
  std::vector<std::size_t> offsets;   ///< size = queries + 1
  std::vector<std::uint32_t> indices;
  std::vector<float> squared_distances;
  std::size_t num_queries() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  std::size_t count(std::size_t q) const { return offsets[q + 1] - offsets[q]; }
};

/// Receives the neighbours of one indexed point from KdTreeT::knn_self_each: `query` is its input index,
/// neighbors[0 .. count) its k nearest. Called concurrently from several threads (for different queries).
using SelfNeighborVisitor = std::function<void(std::uint32_t query, const Neighbor* neighbors, std::size_t count)>;

struct SelfKnnOptions {
  bool sorted = true;    ///< false: the same k neighbours in an unspecified (but deterministic) order, faster
  int num_threads = -1;  ///< threads (0 = all, -1 = the tree's KdTreeSettings::num_threads)
};

struct KdTreeSettings {
  int leaf_size = 16;  ///< max points per leaf; 10-20 is fastest for k = 10..50
  int num_threads = 0; ///< threads for the batched queries (0 = all)
};

template <int Dim>
class KdTreeT {
 public:
  using Point = Eigen::Matrix<float, Dim, 1>;

  explicit KdTreeT(std::vector<Point> points, const KdTreeSettings& settings = {});
  ~KdTreeT();
  KdTreeT(KdTreeT&&) noexcept;
  KdTreeT& operator=(KdTreeT&&) noexcept;
  KdTreeT(const KdTreeT&) = delete;
  KdTreeT& operator=(const KdTreeT&) = delete;

  std::size_t size() const;
  /// Number of finite (indexed) points; size() - num_indexed() points were skipped as NaN / Inf.
  std::size_t num_indexed() const;
  const std::vector<Point>& points() const;
  const KdTreeSettings& settings() const { return settings_; }

  /// k nearest neighbours, sorted by distance; fewer when the set is smaller than k.
  std::vector<Neighbor> knn(const Point& query, std::size_t k) const;
  /// Nearest neighbour; returns false when the tree is empty.
  bool nearest(const Point& query, Neighbor& out) const;
  /// All neighbours within `radius` (not squared), sorted by distance.
  std::vector<Neighbor> radius(const Point& query, float radius) const;
  /// Hybrid: neighbours within `radius`, at most max_k of them (the closest), sorted.
  std::vector<Neighbor> hybrid(const Point& query, float radius, std::size_t max_k) const;

  /// Allocation-free versions for hot loops: write at most k (or max_k) neighbours to `out` (which must
  /// have room for them), sorted, and return how many were written.
  std::size_t knn(const Point& query, std::size_t k, Neighbor* out) const;
  std::size_t hybrid(const Point& query, float radius, std::size_t max_k, Neighbor* out) const;
  /// Radius search into a reused vector (cleared first), sorted by distance.
  void radius(const Point& query, float radius, std::vector<Neighbor>& out) const;
  /// The same neighbours in no particular order (connectivity tests: region growing needs no sort).
  void radius_unsorted(const Point& query, float radius, std::vector<Neighbor>& out) const;
  /// Hybrid search of a run of queries that lie close together in their order (e.g. Morton or
  /// spatial_order() order): exactly the answers of hybrid(queries[i], radius, max_k, ...) for every i, found
  /// in groups of consecutive queries that share one gather of the nearby points (far cheaper than one
  /// search each when neighbouring queries are a few point spacings apart). Query i's neighbours go to
  /// out[i * max_k ...] (room for count * max_k), their number to counts[i]. `bound_hints` (optional, squared
  /// [m^2]): per query, a guess of its max_k-th neighbour's squared distance; any value is safe (a wrong
  /// one only costs time), a tight one saves work. Single-threaded: call it per slice from each thread.
  void hybrid_coherent(const Point* queries, std::size_t count, float radius, std::size_t max_k, Neighbor* out,
                       std::uint32_t* counts, const float* bound_hints = nullptr) const;

  /// Batched, parallel versions. Deterministic for any thread count. knn_batch over the indexed points
  /// themselves (a bitwise copy of points()) takes the faster knn_self path.
  NeighborLists knn_batch(const std::vector<Point>& queries, std::size_t k) const;
  NeighborLists radius_batch(const std::vector<Point>& queries, float radius) const;
  NeighborLists hybrid_batch(const std::vector<Point>& queries, float radius, std::size_t max_k) const;
  /// k-NN of the indexed points themselves (query i = points()[i]); a point is its own first neighbour.
  /// Non-finite points get an empty list.
  NeighborLists knn_self(std::size_t k) const;
  /// k-NN of every indexed point, handed to `visit` instead of stored (same answers as knn_self). Points are
  /// processed leaf by leaf: the candidates near a leaf are gathered once and shared by its points.
  void knn_self_each(std::size_t k, const SelfNeighborVisitor& visit, const SelfKnnOptions& options = {}) const;
  /// Indices of the indexed points in the tree's leaf order: neighbours in space are close in this
  /// order, so visiting queries in it keeps the search cache-warm.
  std::vector<std::uint32_t> spatial_order() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  KdTreeSettings settings_;
};

using KdTree = KdTreeT<3>;
using KdTree2 = KdTreeT<2>;

/// k-d tree over cloud.positions (copies them).
KdTree build_kd_tree(const PointCloud& cloud, const KdTreeSettings& settings = {});

extern template class KdTreeT<3>;
extern template class KdTreeT<2>;

}  // namespace rpk
