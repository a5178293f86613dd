// KdTree over nanoflann (Blanco & Rai, nanoflann: a C++ header-only fork of FLANN, 2014), behind a pimpl.
// nanoflann is only included here (DESIGN rule 5). Our own result sets give every query one exact answer:
// the smallest (squared_distance, index) pairs, inclusive of the radius, with ties broken by index.
#include "rpk/search/kd_tree.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include <nanoflann.hpp>

#include "rpk/core/error.hpp"
#include "search/internal/spatial_sort.hpp"

namespace rpk {
namespace {

using Index = std::uint32_t;

inline bool closer(float da, Index ia, float db, Index ib) { return da < db || (da == db && ia < ib); }

/// Slightly above `d`, so nanoflann's strict `dist < worst` test at the leaves keeps points at exactly d.
/// Bit-level next float: std::nextafter is a library call and showed up as 8 % of a 30-NN query.
inline float inclusive(float d) {
  if (!(d >= 0.0f) || d == std::numeric_limits<float>::infinity()) return d;  // NaN / inf unchanged
  if (d == 0.0f) return std::numeric_limits<float>::denorm_min();              // also for -0
  return std::bit_cast<float>(std::bit_cast<std::uint32_t>(d) + 1u);           // d >= 0: one ulp up
}

/// k smallest (distance, index) pairs with distance <= max_sq, kept sorted in `out` by insertion.
class KnnResultSet {
 public:
  using DistanceType = float;
  using IndexType = Index;
  KnnResultSet(Neighbor* out, std::size_t k, float max_sq, const Index* to_original)
      : out_(out), k_(k), max_sq_(max_sq), bound_(inclusive(max_sq)), to_original_(to_original) {}

  std::size_t size() const { return count_; }
  bool full() const { return count_ == k_; }
  float worstDist() const { return bound_; }

  bool addPoint(float dist, Index tree_index) {
    if (!(dist <= max_sq_)) return true;
    const Index index = to_original_ ? to_original_[tree_index] : tree_index;
    if (count_ == k_ && !closer(dist, index, out_[k_ - 1].squared_distance, out_[k_ - 1].index)) return true;
    std::size_t i = count_ < k_ ? count_ : k_ - 1;
    while (i > 0 && closer(dist, index, out_[i - 1].squared_distance, out_[i - 1].index)) {
      out_[i] = out_[i - 1];
      --i;
    }
    out_[i] = Neighbor{index, dist};
    if (count_ < k_) ++count_;
    if (count_ == k_) bound_ = std::min(inclusive(max_sq_), inclusive(out_[k_ - 1].squared_distance));
    return true;
  }

 private:
  Neighbor* out_;
  std::size_t k_;
  std::size_t count_ = 0;
  float max_sq_;
  float bound_;
  const Index* to_original_;
};

/// Every point with distance <= radius_sq, unsorted (sorted by the caller).
class RadiusResultSet {
 public:
  using DistanceType = float;
  using IndexType = Index;
  RadiusResultSet(std::vector<Neighbor>& out, float radius_sq, const Index* to_original)
      : out_(out), radius_sq_(radius_sq), bound_(inclusive(radius_sq)), to_original_(to_original) {}
  std::size_t size() const { return out_.size(); }
  bool full() const { return true; }
  float worstDist() const { return bound_; }
  bool addPoint(float dist, Index tree_index) {
    if (dist <= radius_sq_) out_.push_back(Neighbor{to_original_ ? to_original_[tree_index] : tree_index, dist});
    return true;
  }

 private:
  std::vector<Neighbor>& out_;
  float radius_sq_;
  float bound_;
  const Index* to_original_;
};

void sort_neighbors(std::vector<Neighbor>& v) {
  std::sort(v.begin(), v.end(),
            [](const Neighbor& a, const Neighbor& b) { return closer(a.squared_distance, a.index, b.squared_distance, b.index); });
}

template <int Dim>
struct PointAdaptor {
  const float* data = nullptr;  // Dim floats per point, contiguous
  std::size_t count = 0;
  std::size_t kdtree_get_point_count() const { return count; }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return data[i * Dim + d]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};

constexpr std::size_t kQueryGrain = 256;

}  // namespace

template <int Dim>
struct KdTreeT<Dim>::Impl {
  using Adaptor = PointAdaptor<Dim>;
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor, float, Index>, Adaptor,
                                                   Dim, Index>;
  std::vector<Point> points;            // all input points, as given
  std::vector<Point> finite_points;     // only when some input points are non-finite
  std::vector<Index> to_original;       // finite_points[i] is points[to_original[i]]
  Adaptor adaptor;
  std::unique_ptr<Tree> tree;

  const Index* map() const { return to_original.empty() ? nullptr : to_original.data(); }
  std::size_t indexed() const { return adaptor.count; }

  template <class ResultSet>
  void search(const Point& q, ResultSet& rs) const {
    if (adaptor.count == 0 || !q.allFinite()) return;
    tree->findNeighbors(rs, q.data(), nanoflann::SearchParams(32, 0.0f, false));
  }
};

template <int Dim>
KdTreeT<Dim>::KdTreeT(std::vector<Point> points, const KdTreeSettings& settings)
    : impl_(std::make_unique<Impl>()), settings_(settings) {
  if (settings.leaf_size < 1) throw InvalidArgument("KdTreeSettings.leaf_size must be >= 1, got " + std::to_string(settings.leaf_size));
  if (points.size() >= std::size_t(std::numeric_limits<Index>::max()))
    throw InvalidArgument("KdTree: too many points (" + std::to_string(points.size()) + "), at most 2^32 - 2");
  impl_->points = std::move(points);
  const auto& pts = impl_->points;
  std::size_t finite = 0;
  for (const auto& p : pts) finite += p.allFinite() ? 1 : 0;
  if (finite == pts.size()) {
    impl_->adaptor.data = pts.empty() ? nullptr : pts.front().data();
    impl_->adaptor.count = pts.size();
  } else {
    impl_->finite_points.reserve(finite);
    impl_->to_original.reserve(finite);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!pts[i].allFinite()) continue;
      impl_->finite_points.push_back(pts[i]);
      impl_->to_original.push_back(Index(i));
    }
    impl_->adaptor.data = impl_->finite_points.empty() ? nullptr : impl_->finite_points.front().data();
    impl_->adaptor.count = finite;
  }
  static_assert(sizeof(Point) == Dim * sizeof(float), "points must be tightly packed");
  impl_->tree = std::make_unique<typename Impl::Tree>(Dim, impl_->adaptor,
                                                      nanoflann::KDTreeSingleIndexAdaptorParams(std::size_t(settings.leaf_size)));
}

template <int Dim>
KdTreeT<Dim>::~KdTreeT() = default;
template <int Dim>
KdTreeT<Dim>::KdTreeT(KdTreeT&&) noexcept = default;
template <int Dim>
KdTreeT<Dim>& KdTreeT<Dim>::operator=(KdTreeT&&) noexcept = default;

template <int Dim>
std::size_t KdTreeT<Dim>::size() const {
  return impl_->points.size();
}
template <int Dim>
std::size_t KdTreeT<Dim>::num_indexed() const {
  return impl_->indexed();
}
template <int Dim>
const std::vector<typename KdTreeT<Dim>::Point>& KdTreeT<Dim>::points() const {
  return impl_->points;
}

template <int Dim>
std::size_t KdTreeT<Dim>::knn(const Point& query, std::size_t k, Neighbor* out) const {
  if (k == 0) return 0;
  KnnResultSet rs(out, k, std::numeric_limits<float>::infinity(), impl_->map());
  impl_->search(query, rs);
  return rs.size();
}

template <int Dim>
std::size_t KdTreeT<Dim>::hybrid(const Point& query, float radius, std::size_t max_k, Neighbor* out) const {
  if (max_k == 0 || !(radius >= 0.0f)) return 0;
  KnnResultSet rs(out, max_k, radius * radius, impl_->map());
  impl_->search(query, rs);
  return rs.size();
}

template <int Dim>
void KdTreeT<Dim>::radius(const Point& query, float radius, std::vector<Neighbor>& out) const {
  out.clear();
  if (!(radius >= 0.0f)) return;
  RadiusResultSet rs(out, radius * radius, impl_->map());
  impl_->search(query, rs);
  sort_neighbors(out);
}

template <int Dim>
std::vector<Neighbor> KdTreeT<Dim>::knn(const Point& query, std::size_t k) const {
  std::vector<Neighbor> out(std::min(k, impl_->indexed()));
  out.resize(knn(query, out.size(), out.data()));
  return out;
}

template <int Dim>
bool KdTreeT<Dim>::nearest(const Point& query, Neighbor& out) const {
  return knn(query, 1, &out) == 1;
}

template <int Dim>
std::vector<Neighbor> KdTreeT<Dim>::radius(const Point& query, float r) const {
  std::vector<Neighbor> out;
  radius(query, r, out);
  return out;
}

template <int Dim>
std::vector<Neighbor> KdTreeT<Dim>::hybrid(const Point& query, float r, std::size_t max_k) const {
  std::vector<Neighbor> out(std::min(max_k, impl_->indexed()));
  out.resize(hybrid(query, r, out.size(), out.data()));
  return out;
}

namespace {

constexpr std::size_t kMortonMinQueries = 4096;  // below this, sorting the queries costs more than it saves

/// Visiting order for a batch: Morton order for large batches, none (input order) for small ones.
template <int Dim>
std::vector<std::uint32_t> visit_order(const std::vector<Eigen::Matrix<float, Dim, 1>>& queries) {
  if (queries.size() < kMortonMinQueries) return {};
  return internal::morton_order<Dim>(queries);
}

/// Runs `query(i, scratch, capacity) -> count` for every query (visited in `order` when given) into fixed
/// per-query slots, then compacts into CSR in query order. For answers with a known bound (k-NN, hybrid).
template <class Query>
NeighborLists bounded_batch(std::size_t num_queries, std::size_t capacity, int num_threads, const std::vector<std::uint32_t>& order,
                            Query&& query) {
  NeighborLists lists;
  lists.offsets.assign(num_queries + 1, 0);
  std::vector<Neighbor> slots(num_queries * capacity);
  std::vector<std::size_t> counts(num_queries, 0);
  parallel_for(
      num_queries,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t o = b; o < e; ++o) {
          const std::size_t i = order.empty() ? o : order[o];
          counts[i] = query(i, slots.data() + i * capacity, capacity);
        }
      },
      {num_threads, kQueryGrain});
  for (std::size_t i = 0; i < num_queries; ++i) lists.offsets[i + 1] = lists.offsets[i] + counts[i];
  lists.indices.resize(lists.offsets.back());
  lists.squared_distances.resize(lists.offsets.back());
  parallel_for(
      num_queries,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
          const Neighbor* src = slots.data() + i * capacity;
          for (std::size_t j = 0; j < counts[i]; ++j) {
            lists.indices[lists.offsets[i] + j] = src[j].index;
            lists.squared_distances[lists.offsets[i] + j] = src[j].squared_distance;
          }
        }
      },
      {num_threads, kQueryGrain * 4});
  return lists;
}

}  // namespace

template <int Dim>
NeighborLists KdTreeT<Dim>::knn_batch(const std::vector<Point>& queries, std::size_t k) const {
  const std::size_t cap = std::min(k, impl_->indexed());
  return bounded_batch(queries.size(), cap, settings_.num_threads, visit_order<Dim>(queries),
                       [&](std::size_t i, Neighbor* out, std::size_t c) { return knn(queries[i], c, out); });
}

template <int Dim>
NeighborLists KdTreeT<Dim>::knn_self(std::size_t k) const {
  const std::size_t cap = std::min(k, impl_->indexed());
  const auto& pts = impl_->points;
  // The tree's leaf order is already spatially coherent; non-finite points (absent from it) get empty lists.
  return bounded_batch(pts.size(), cap, settings_.num_threads, pts.size() == impl_->indexed() ? spatial_order() : std::vector<std::uint32_t>{},
                       [&](std::size_t i, Neighbor* out, std::size_t c) { return knn(pts[i], c, out); });
}

template <int Dim>
NeighborLists KdTreeT<Dim>::hybrid_batch(const std::vector<Point>& queries, float r, std::size_t max_k) const {
  const std::size_t cap = std::min(max_k, impl_->indexed());
  return bounded_batch(queries.size(), cap, settings_.num_threads, visit_order<Dim>(queries),
                       [&](std::size_t i, Neighbor* out, std::size_t c) { return hybrid(queries[i], r, c, out); });
}

template <int Dim>
NeighborLists KdTreeT<Dim>::radius_batch(const std::vector<Point>& queries, float r) const {
  // Unbounded answers: each fixed chunk of the visiting order appends to its own buffer and remembers
  // where each query's list starts; the lists are then gathered in query order.
  const std::size_t n = queries.size();
  const std::vector<std::uint32_t> order = visit_order<Dim>(queries);
  const std::size_t chunks = (n + kQueryGrain - 1) / kQueryGrain;
  std::vector<std::vector<Neighbor>> chunk_results(chunks);
  std::vector<std::size_t> counts(n, 0), start_in_chunk(n, 0);
  parallel_for(
      n,
      [&](std::size_t b, std::size_t e) {
        auto& acc = chunk_results[b / kQueryGrain];
        std::vector<Neighbor> one;
        for (std::size_t o = b; o < e; ++o) {
          const std::size_t i = order.empty() ? o : order[o];
          radius(queries[i], r, one);
          counts[i] = one.size();
          start_in_chunk[i] = acc.size();
          acc.insert(acc.end(), one.begin(), one.end());
        }
      },
      {settings_.num_threads, kQueryGrain});
  NeighborLists lists;
  lists.offsets.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) lists.offsets[i + 1] = lists.offsets[i] + counts[i];
  lists.indices.resize(lists.offsets.back());
  lists.squared_distances.resize(lists.offsets.back());
  std::vector<std::size_t> chunk_of(n);
  for (std::size_t o = 0; o < n; ++o) chunk_of[order.empty() ? o : order[o]] = o / kQueryGrain;
  parallel_for(
      n,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
          const Neighbor* src = chunk_results[chunk_of[i]].data() + start_in_chunk[i];
          for (std::size_t j = 0; j < counts[i]; ++j) {
            lists.indices[lists.offsets[i] + j] = src[j].index;
            lists.squared_distances[lists.offsets[i] + j] = src[j].squared_distance;
          }
        }
      },
      {settings_.num_threads, kQueryGrain * 4});
  return lists;
}

template <int Dim>
std::vector<std::uint32_t> KdTreeT<Dim>::spatial_order() const {
  std::vector<std::uint32_t> order(impl_->tree->vAcc.begin(), impl_->tree->vAcc.end());
  if (const Index* map = impl_->map())
    for (auto& i : order) i = map[i];
  return order;
}

KdTree build_kd_tree(const PointCloud& cloud, const KdTreeSettings& settings) {
  return KdTree(cloud.positions, settings);
}

template class KdTreeT<3>;
template class KdTreeT<2>;

}  // namespace rpk
