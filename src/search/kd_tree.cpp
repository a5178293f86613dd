// KdTree: our own sliding-midpoint tree, built in place over the points (flattening a nanoflann tree cost
// 40 % more build time, mostly the random gather into leaf order) and searched by our own code:
// 16-byte nodes in depth-first order, the points stored in leaf order (each leaf's points contiguous),
// a fixed-size sorted result array, and the incremental per-axis lower bound of Arya & Mount ("Algorithms
// for fast vector quantization", DCC 1993) for pruning.
// Every query has one exact answer: the smallest (squared_distance, index) pairs, inclusive of the
// radius, with ties broken by index.
#include "rpk/search/kd_tree.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "rpk/core/error.hpp"
#include "search/internal/large_buffer.hpp"
#include "search/internal/spatial_sort.hpp"

namespace rpk {
namespace {

using Index = std::uint32_t;

inline bool closer(float da, Index ia, float db, Index ib) { return da < db || (da == db && ia < ib); }

void sort_neighbors(std::vector<Neighbor>& v) {
  std::sort(v.begin(), v.end(),
            [](const Neighbor& a, const Neighbor& b) { return closer(a.squared_distance, a.index, b.squared_distance, b.index); });
}

constexpr std::size_t kQueryGrain = 256;
constexpr std::uint32_t kLeaf = 0x80000000u;

/// One node of the tree, 16 bytes, in depth-first order (the first child follows its parent).
/// Inner: lo / hi = largest coordinate of the first child and smallest of the second along axis `b`,
/// `a` = index of the second child. Leaf: points [a, a + (b & ~kLeaf)) of the leaf-ordered arrays.
struct FlatNode {
  float lo = 0.0f, hi = 0.0f;
  std::uint32_t a = 0, b = 0;
};

/// The tree as the queries see it: nodes, the finite points in leaf order and their input indices.
template <int Dim>
struct FlatTree {
  std::vector<FlatNode> nodes;
  internal::LargeBuffer<float> coords;  // Dim floats per point, leaf order (huge pages: fewer faults)
  std::vector<Index> ids;     // input index of each leaf-ordered point
  std::array<float, Dim> lo{}, hi{};  // bounding box of the indexed points
};

/// Squared distance, summed axis after axis (the same order as the lower bound below and the tests).
template <int Dim>
inline float squared_distance(const float* q, const float* p) {
  float d = 0.0f;
  for (int a = 0; a < Dim; ++a) {
    const float t = q[a] - p[a];
    d += t * t;
  }
  return d;
}

/// Lower bound of the distance from q to any point of a cell whose per-axis gaps to q are `gaps`.
/// Rounding is monotonic and the sum runs in the same order as squared_distance, so for every point p of
/// the cell lower_bound(gaps) <= squared_distance(q, p) holds exactly: pruning with `bound < lower` never
/// drops a point at distance <= bound, which keeps radius inclusion and tie breaking exact.
template <int Dim>
inline float lower_bound(const std::array<float, Dim>& gaps) {
  float d = 0.0f;
  for (int a = 0; a < Dim; ++a) d += gaps[a] * gaps[a];
  return d;
}

/// (distance, index) as one integer whose order is the (distance, then index) order: squared distances
/// are >= +0 and never NaN, and the bits of non-negative floats order like their values.
inline std::uint64_t rank_key(float d, Index index) { return (std::uint64_t(std::bit_cast<std::uint32_t>(d)) << 32) | index; }
inline std::uint64_t rank_key(const Neighbor& n) { return rank_key(n.squared_distance, n.index); }

/// The k smallest (distance, index) pairs with distance <= max_sq, kept sorted in `out` by insertion
/// (one integer comparison per shifted element).
struct KnnState {
  Neighbor* out;
  std::size_t k;
  std::size_t count = 0;
  float bound;  // a point is a candidate iff its distance <= bound (equal distances then go by index)
  KnnState(Neighbor* o, std::size_t kk, float max_sq) : out(o), k(kk), bound(max_sq) {}

  void add(float d, Index index) {
    const std::uint64_t key = rank_key(d, index);
    std::size_t i = count;
    if (count == k) {
      if (key >= rank_key(out[k - 1])) return;
      i = k - 1;
    } else {
      ++count;
    }
    while (i > 0 && key < rank_key(out[i - 1])) {
      out[i] = out[i - 1];
      --i;
    }
    out[i] = Neighbor{index, d};
    if (count == k) bound = out[k - 1].squared_distance;
  }
  std::size_t finish() const { return count; }
};

template <int Dim>
void knn_search(const FlatTree<Dim>& t, std::uint32_t node, const float* q, std::array<float, Dim>& gaps, KnnState& st) {
  const FlatNode& nd = t.nodes[node];
  if (nd.b & kLeaf) {
    // The distances of a block of the leaf first (a branch-free loop), then the tests: ~5 % faster 30-NN.
    constexpr std::uint32_t kBlock = 16;
    float d[kBlock];
    const std::uint32_t end = nd.a + (nd.b & ~kLeaf);
    for (std::uint32_t first = nd.a; first < end; first += kBlock) {
      const std::uint32_t m = std::min(kBlock, end - first);
      const float* p = t.coords.data() + std::size_t(first) * Dim;
      for (std::uint32_t j = 0; j < m; ++j) d[j] = squared_distance<Dim>(q, p + std::size_t(j) * Dim);
      for (std::uint32_t j = 0; j < m; ++j)
        if (d[j] <= st.bound) st.add(d[j], t.ids[first + j]);
    }
    return;
  }
  const int axis = int(nd.b);
  const float v = q[axis];
  std::uint32_t near_child = node + 1, far_child = nd.a;
  float cut = nd.hi - v;  // gap to the second child
  if ((v - nd.lo) + (v - nd.hi) >= 0.0f) {
    std::swap(near_child, far_child);
    cut = v - nd.lo;  // gap to the first child
  }
  knn_search<Dim>(t, near_child, q, gaps, st);
  const float old = gaps[axis];
  gaps[axis] = std::max(old, std::max(cut, 0.0f));
  if (lower_bound<Dim>(gaps) <= st.bound) knn_search<Dim>(t, far_child, q, gaps, st);
  gaps[axis] = old;
}

template <int Dim>
void radius_search(const FlatTree<Dim>& t, std::uint32_t node, const float* q, std::array<float, Dim>& gaps, float r2,
                   std::vector<Neighbor>& out) {
  const FlatNode& nd = t.nodes[node];
  if (nd.b & kLeaf) {
    const std::uint32_t end = nd.a + (nd.b & ~kLeaf);
    const float* p = t.coords.data() + std::size_t(nd.a) * Dim;
    for (std::uint32_t j = nd.a; j < end; ++j, p += Dim) {
      const float d = squared_distance<Dim>(q, p);
      if (d <= r2) out.push_back(Neighbor{t.ids[j], d});
    }
    return;
  }
  const int axis = int(nd.b);
  const float v = q[axis];
  std::uint32_t near_child = node + 1, far_child = nd.a;
  float cut = nd.hi - v;
  if ((v - nd.lo) + (v - nd.hi) >= 0.0f) {
    std::swap(near_child, far_child);
    cut = v - nd.lo;
  }
  radius_search<Dim>(t, near_child, q, gaps, r2, out);
  const float old = gaps[axis];
  gaps[axis] = std::max(old, std::max(cut, 0.0f));
  if (lower_bound<Dim>(gaps) <= r2) radius_search<Dim>(t, far_child, q, gaps, r2, out);
  gaps[axis] = old;
}

/// Per-axis gaps from q to the bounding box of the indexed points (0 inside).
template <int Dim>
std::array<float, Dim> root_gaps(const FlatTree<Dim>& t, const float* q) {
  std::array<float, Dim> g{};
  for (int a = 0; a < Dim; ++a) g[a] = q[a] < t.lo[a] ? t.lo[a] - q[a] : q[a] > t.hi[a] ? q[a] - t.hi[a] : 0.0f;
  return g;
}

}  // namespace

template <int Dim>
struct KdTreeT<Dim>::Impl {
  std::vector<Point> points;  // all input points, as given
  FlatTree<Dim> flat;

  std::size_t indexed() const { return flat.ids.size(); }
  bool searchable(const Point& q) const { return !flat.nodes.empty() && q.allFinite(); }
};

namespace {

template <int Dim>
struct Box {
  std::array<float, Dim> lo, hi;
  static Box empty() {
    Box b;
    b.lo.fill(std::numeric_limits<float>::infinity());
    b.hi.fill(-std::numeric_limits<float>::infinity());
    return b;
  }
  void add(const float* p) {
    for (int a = 0; a < Dim; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
};

/// Builds the subtree over leaf-order points [first, last) whose tight bounding box is `box`, in place:
/// sliding-midpoint split of the widest side of the box (Maneewongvatana & Mount 1999), partitioning the
/// coordinates and ids together so every pass runs over contiguous memory. The child boxes are gathered
/// while partitioning. Appends the nodes depth first and returns the subtree's root index.
template <int Dim>
std::uint32_t build_subtree(FlatTree<Dim>& t, std::uint32_t first, std::uint32_t last, const Box<Dim>& box, std::uint32_t leaf_size) {
  const auto at = std::uint32_t(t.nodes.size());
  t.nodes.emplace_back();
  int axis = 0;
  for (int a = 1; a < Dim; ++a)
    if (box.hi[a] - box.lo[a] > box.hi[axis] - box.lo[axis]) axis = a;
  const float lo = box.lo[axis], hi = box.hi[axis];
  if (last - first <= leaf_size || !(hi > lo)) {  // small, or all points identical: a leaf
    t.nodes[at].a = first;
    t.nodes[at].b = kLeaf | (last - first);
    return at;
  }
  float split = lo + 0.5f * (hi - lo);
  if (split <= lo) split = hi;  // adjacent floats: the points at `lo` go left, those at `hi` right
  // Partition: [first, mid) has coordinate < split, [mid, last) >= split; both are non-empty.
  float* c = t.coords.data();
  Index* ids = t.ids.data();
  Box<Dim> left = Box<Dim>::empty(), right = Box<Dim>::empty();
  std::uint32_t i = first, j = last;
  while (true) {
    while (i < j && c[std::size_t(i) * Dim + std::size_t(axis)] < split) left.add(c + std::size_t(i++) * Dim);
    while (i < j && !(c[std::size_t(j - 1) * Dim + std::size_t(axis)] < split)) right.add(c + std::size_t(--j) * Dim);
    if (i >= j) break;
    for (int a = 0; a < Dim; ++a) std::swap(c[std::size_t(i) * Dim + std::size_t(a)], c[std::size_t(j - 1) * Dim + std::size_t(a)]);
    std::swap(ids[i], ids[j - 1]);
  }
  const std::uint32_t mid = i;
  t.nodes[at].lo = left.hi[axis];   // largest coordinate of the first child along the axis
  t.nodes[at].hi = right.lo[axis];  // smallest of the second
  t.nodes[at].b = std::uint32_t(axis);
  build_subtree<Dim>(t, first, mid, left, leaf_size);  // lands at at + 1
  const std::uint32_t second = build_subtree<Dim>(t, mid, last, right, leaf_size);
  t.nodes[at].a = second;
  return at;
}

}  // namespace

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
  if (finite == 0) return;
  // The finite points, in input order, become the leaf-order arrays once the build has partitioned them.
  FlatTree<Dim>& flat = impl_->flat;
  flat.coords = internal::LargeBuffer<float>(finite * Dim);
  flat.ids.reserve(finite);  // filled by push_back: no zero-fill pass over a buffer about to be overwritten
  Box<Dim> box = Box<Dim>::empty();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) continue;
    float* c = flat.coords.data() + flat.ids.size() * Dim;
    for (int a = 0; a < Dim; ++a) c[a] = pts[i][a];
    box.add(c);
    flat.ids.push_back(Index(i));
  }
  flat.nodes.reserve(4 * finite / std::size_t(settings.leaf_size) + 1);
  build_subtree<Dim>(flat, 0, std::uint32_t(finite), box, std::uint32_t(settings.leaf_size));
  flat.lo = box.lo;
  flat.hi = box.hi;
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
  if (k == 0 || !impl_->searchable(query)) return 0;
  KnnState st(out, k, std::numeric_limits<float>::infinity());
  auto gaps = root_gaps<Dim>(impl_->flat, query.data());
  knn_search<Dim>(impl_->flat, 0, query.data(), gaps, st);
  return st.finish();
}

template <int Dim>
std::size_t KdTreeT<Dim>::hybrid(const Point& query, float radius, std::size_t max_k, Neighbor* out) const {
  if (max_k == 0 || !(radius >= 0.0f) || !impl_->searchable(query)) return 0;
  KnnState st(out, max_k, radius * radius);
  auto gaps = root_gaps<Dim>(impl_->flat, query.data());
  if (lower_bound<Dim>(gaps) <= st.bound) knn_search<Dim>(impl_->flat, 0, query.data(), gaps, st);
  return st.finish();
}

template <int Dim>
void KdTreeT<Dim>::radius(const Point& query, float radius, std::vector<Neighbor>& out) const {
  out.clear();
  if (!(radius >= 0.0f) || !impl_->searchable(query)) return;
  const float r2 = radius * radius;
  auto gaps = root_gaps<Dim>(impl_->flat, query.data());
  if (lower_bound<Dim>(gaps) <= r2) radius_search<Dim>(impl_->flat, 0, query.data(), gaps, r2, out);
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

/// Runs `query(o, i, scratch, capacity) -> count` for every query i = order[o] (i = o without an order) into fixed
/// per-query slots, then compacts into CSR in query order. For answers with a known bound (k-NN, hybrid).
/// Visits o = 0 .. num_visits - 1 (num_visits <= num_queries); queries not visited get empty lists.
template <class Query>
NeighborLists bounded_batch(std::size_t num_queries, std::size_t num_visits, std::size_t capacity, int num_threads,
                            const std::vector<std::uint32_t>& order, Query&& query) {
  NeighborLists lists;
  lists.offsets.assign(num_queries + 1, 0);
  std::vector<Neighbor> slots(num_queries * capacity);
  std::vector<std::size_t> counts(num_queries, 0);
  parallel_for(
      num_visits,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t o = b; o < e; ++o) {
          const std::size_t i = order.empty() ? o : order[o];
          counts[i] = query(o, i, slots.data() + i * capacity, capacity);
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
  return bounded_batch(queries.size(), queries.size(), cap, settings_.num_threads, visit_order<Dim>(queries),
                       [&](std::size_t, std::size_t i, Neighbor* out, std::size_t c) { return knn(queries[i], c, out); });
}

template <int Dim>
NeighborLists KdTreeT<Dim>::knn_self(std::size_t k) const {
  const std::size_t cap = std::min(k, impl_->indexed());
  // Visited in the tree's leaf order (spatially coherent); non-finite points, absent from it, keep empty lists.
  const auto& pts = impl_->points;
  return bounded_batch(pts.size(), impl_->indexed(), cap, settings_.num_threads, impl_->flat.ids,
                       [&](std::size_t, std::size_t i, Neighbor* out, std::size_t c) { return knn(pts[i], c, out); });
}

template <int Dim>
NeighborLists KdTreeT<Dim>::hybrid_batch(const std::vector<Point>& queries, float r, std::size_t max_k) const {
  const std::size_t cap = std::min(max_k, impl_->indexed());
  return bounded_batch(queries.size(), queries.size(), cap, settings_.num_threads, visit_order<Dim>(queries),
                       [&](std::size_t, std::size_t i, Neighbor* out, std::size_t c) { return hybrid(queries[i], r, c, out); });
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
  return impl_->flat.ids;  // leaf order
}

KdTree build_kd_tree(const PointCloud& cloud, const KdTreeSettings& settings) {
  return KdTree(cloud.positions, settings);
}

template class KdTreeT<3>;
template class KdTreeT<2>;

}  // namespace rpk
