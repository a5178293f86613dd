// KdTree: our own sliding-midpoint tree, built in place over the points (flattening a nanoflann tree cost
// 40 % more build time, mostly the random gather into leaf order) and searched by our own code:
// 16-byte nodes in depth-first order, the points stored in leaf order (each leaf's points contiguous),
// a fixed-size sorted result array, and the incremental per-axis lower bound of Arya & Mount ("Algorithms
// for fast vector quantization", DCC 1993) for pruning.
// Every query has one exact answer: the smallest (squared_distance, index) pairs, inclusive of the
// radius, with ties broken by index.
// The k-NN of the indexed points themselves (knn_self) runs leaf by leaf: one exact search for the point
// nearest the leaf's centre bounds every other point's k-th distance by the triangle inequality, the
// points within the largest bound of the leaf's box are gathered once into SoA arrays, and each point of
// the leaf filters them branch-free against its own bound and selects its k among the survivors.
// hybrid_coherent does the same for a run of outside queries that lie close together (Morton order): groups
// of 16 consecutive queries share one gather around their box, bounded through one representative's answer
// or the caller's per-query hints.
#include "rpk/search/kd_tree.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "rpk/core/error.hpp"
#include "search/internal/huge_page_vector.hpp"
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
/// `a` = index of the second child. Leaf: points [a, a + (b & ~kLeaf)) of the leaf-ordered arrays, and
/// the bits of `lo` hold the leaf's ordinal (its tight box is FlatTree::leaf_boxes[ordinal]).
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
  std::vector<float> leaf_boxes;      // per leaf, in leaf order: its tight box (lo[Dim], then hi[Dim])
};

inline std::uint32_t leaf_ordinal(const FlatNode& leaf) { return std::bit_cast<std::uint32_t>(leaf.lo); }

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
  void add(float d, Index index, std::uint32_t /*leaf-order position*/) { add(d, index); }
  std::size_t finish() const { return count; }
};

/// KnnState that also keeps each neighbour's leaf-order position (pos[0 .. count)), so its coordinates can
/// be read back from the leaf-ordered array, which the search just touched (the input-order points may
/// be anywhere in memory).
struct KnnStateWithPositions : KnnState {
  std::uint32_t* pos;
  KnnStateWithPositions(Neighbor* o, std::uint32_t* p, std::size_t kk, float max_sq) : KnnState(o, kk, max_sq), pos(p) {}
  void add(float d, Index index, std::uint32_t position) {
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
      pos[i] = pos[i - 1];
      --i;
    }
    out[i] = Neighbor{index, d};
    pos[i] = position;
    if (count == k) bound = out[k - 1].squared_distance;
  }
};

/// Squared distance from q to the tight box of leaf `nd`: at most the distance to any of its points.
template <int Dim>
inline float leaf_box_distance(const FlatTree<Dim>& t, const FlatNode& nd, const float* q) {
  const float* lb = t.leaf_boxes.data() + std::size_t(leaf_ordinal(nd)) * 2 * Dim;
  float near = 0.0f;
  for (int a = 0; a < Dim; ++a) {
    const float g = std::max(std::max(lb[a] - q[a], q[a] - lb[Dim + a]), 0.0f);
    near += g * g;
  }
  return near;
}

/// Adds the points of leaf `nd` within st.bound of q to st.
template <int Dim, class State>
inline void scan_leaf(const FlatTree<Dim>& t, const FlatNode& nd, const float* q, State& st) {
  // Skip the leaf when its tight box is beyond the bound (the cell bound above is looser), then the
  // distances of a block of the leaf first (a branch-free loop), then the tests: ~5 % faster 30-NN.
  if (st.count == st.k) {
    const float* lb = t.leaf_boxes.data() + std::size_t(leaf_ordinal(nd)) * 2 * Dim;
    float near = 0.0f;
    for (int a = 0; a < Dim; ++a) {
      const float g = std::max(std::max(lb[a] - q[a], q[a] - lb[Dim + a]), 0.0f);
      near += g * g;
    }
    if (near > st.bound) return;
  }
  constexpr std::uint32_t kBlock = 16;
  float d[kBlock];
  const std::uint32_t end = nd.a + (nd.b & ~kLeaf);
  for (std::uint32_t first = nd.a; first < end; first += kBlock) {
    const std::uint32_t m = std::min(kBlock, end - first);
    const float* p = t.coords.data() + std::size_t(first) * Dim;
    for (std::uint32_t j = 0; j < m; ++j) d[j] = squared_distance<Dim>(q, p + std::size_t(j) * Dim);
    for (std::uint32_t j = 0; j < m; ++j)
      if (d[j] <= st.bound) st.add(d[j], t.ids[first + j], first + j);
  }
}

template <int Dim, class State = KnnState>
void knn_search(const FlatTree<Dim>& t, std::uint32_t node, const float* q, std::array<float, Dim>& gaps, State& st) {
  const FlatNode& nd = t.nodes[node];
  if (nd.b & kLeaf) {
    scan_leaf<Dim, State>(t, nd, q, st);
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
  knn_search<Dim, State>(t, near_child, q, gaps, st);
  const float old = gaps[axis];
  gaps[axis] = std::max(old, std::max(cut, 0.0f));
  if (lower_bound<Dim>(gaps) <= st.bound) knn_search<Dim, State>(t, far_child, q, gaps, st);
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
    t.nodes[at].lo = std::bit_cast<float>(std::uint32_t(t.leaf_boxes.size() / (2 * Dim)));
    t.leaf_boxes.insert(t.leaf_boxes.end(), box.lo.begin(), box.lo.end());
    t.leaf_boxes.insert(t.leaf_boxes.end(), box.hi.begin(), box.hi.end());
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


/// Per-chunk scratch of the leaf-by-leaf self k-NN: the candidates gathered around one leaf, stored SoA so
/// the per-query distance loop vectorizes, and the per-query work arrays.
template <int Dim>
struct SelfKnnScratch {
  std::array<std::vector<float>, Dim> coord;
  std::vector<Index> id;
  std::vector<float> dist;
  std::vector<std::uint64_t> keys, chosen;  // survivors; the same in selection order
  std::vector<std::uint8_t> bins;
  std::vector<float> bounds;
  std::vector<Neighbor> result;
  std::size_t count = 0;  // gathered candidates
  std::vector<float> prev_points, prev_radius;  // the previous leaf's points and their k-th distances (not squared)
  std::size_t prev_count = 0;

  void make_room(std::size_t extra) {  // the gather appends branch-free, so room is made before each leaf
    if (count + extra <= id.size()) return;
    const std::size_t cap = std::max(2 * id.size(), count + extra + 256);
    for (auto& c : coord) c.resize(cap);
    id.resize(cap);
    dist.resize(cap);
    keys.resize(cap);
    chosen.resize(cap);
    bins.resize(cap);
  }
};

/// Appends to `s` every point of the subtree at `node` whose squared distance to `box` is <= g2. `gaps` are
/// the per-axis gaps from the box to the subtree's cell. Rounding is monotonic, so a point at computed
/// distance <= g2 from any query inside the box has computed box distance <= g2 and is never missed.
template <int Dim>
void gather_near_box(const FlatTree<Dim>& t, std::uint32_t node, const Box<Dim>& box, std::array<float, Dim>& gaps, float g2,
                     SelfKnnScratch<Dim>& s) {
  const FlatNode& nd = t.nodes[node];
  if (nd.b & kLeaf) {
    const std::uint32_t m = nd.b & ~kLeaf;
    // The leaf's tight box: nearest and farthest box-to-box distances decide the whole leaf at once
    // when they can (both bound every point's computed box distance, rounding included).
    const float* lb = t.leaf_boxes.data() + std::size_t(leaf_ordinal(nd)) * 2 * Dim;
    float near = 0.0f, far = 0.0f;
    for (int a = 0; a < Dim; ++a) {
      const float gn = std::max(std::max(box.lo[a] - lb[Dim + a], lb[a] - box.hi[a]), 0.0f);
      const float gf = std::max(std::max(box.lo[a] - lb[a], lb[Dim + a] - box.hi[a]), 0.0f);
      near += gn * gn;
      far += gf * gf;
    }
    if (near > g2) return;
    s.make_room(m);
    const float* p = t.coords.data() + std::size_t(nd.a) * Dim;
    std::size_t n = s.count;
    if (far <= g2) {
      for (std::uint32_t j = 0; j < m; ++j, p += Dim) {
        for (int a = 0; a < Dim; ++a) s.coord[std::size_t(a)][n + j] = p[a];
        s.id[n + j] = t.ids[nd.a + j];
      }
      s.count = n + m;
      return;
    }
    for (std::uint32_t j = 0; j < m; ++j, p += Dim) {
      float d = 0.0f;
      for (int a = 0; a < Dim; ++a) {
        const float g = std::max(std::max(box.lo[a] - p[a], p[a] - box.hi[a]), 0.0f);  // 0 inside
        d += g * g;
      }
      for (int a = 0; a < Dim; ++a) s.coord[std::size_t(a)][n] = p[a];
      s.id[n] = t.ids[nd.a + j];
      n += d <= g2 ? 1 : 0;
    }
    s.count = n;
    return;
  }
  const int axis = int(nd.b);
  const float old = gaps[axis];
  gaps[axis] = std::max(old, box.lo[axis] - nd.lo);  // first child: coordinates <= lo
  if (lower_bound<Dim>(gaps) <= g2) gather_near_box<Dim>(t, node + 1, box, gaps, g2, s);
  gaps[axis] = std::max(old, nd.hi - box.hi[axis]);  // second child: coordinates >= hi
  if (lower_bound<Dim>(gaps) <= g2) gather_near_box<Dim>(t, nd.a, box, gaps, g2, s);
  gaps[axis] = old;
}

/// Sorts a short run of keys in place (insertion sort; the runs here are bins of one or two keys).
inline void sort_short_run(std::uint64_t* first, std::uint64_t* last) {
  if (last - first > 16) {
    std::sort(first, last);
    return;
  }
  for (std::uint64_t* i = first + 1; i < last; ++i) {
    const std::uint64_t key = *i;
    std::uint64_t* j = i;
    for (; j > first && key < j[-1]; --j) *j = j[-1];
    *j = key;
  }
}

constexpr int kSelectBins = 64;

/// Moves the k smallest of keys[0 .. kept) (kept >= k, every distance <= b) to out[0 .. k), sorted or not.
/// A counting sort into bins of equal width in squared distance (on a surface the neighbours spread about
/// evenly over them) does the bulk without a comparison: every key in a bin below the k-th key's bin B is
/// in, every key above B is out, and only the few keys of B (and, for a sorted answer, of each lower
/// bin) are compared. bin(d) is monotonic in d, so this is exact, ties by index included.
inline void select_smallest(const std::uint64_t* keys, std::size_t kept, std::size_t k, float b, bool sorted, std::uint8_t* bins,
                            std::uint64_t* out) {
  if (!(b >= 1e-30f && b <= 1e30f)) {  // distances all 0, denormal or huge: no safe bin width
    std::copy(keys, keys + kept, out);
    if (kept > k) std::nth_element(out, out + (k - 1), out + kept);
    if (sorted) std::sort(out, out + k);
    return;
  }
  const float inv_width = float(kSelectBins) / b;
  std::uint32_t count[kSelectBins] = {};
  for (std::size_t i = 0; i < kept; ++i) {
    const float d = std::bit_cast<float>(std::uint32_t(keys[i] >> 32));
    bins[i] = std::uint8_t(std::min(d * inv_width, float(kSelectBins - 1)));
    ++count[bins[i]];
  }
  std::uint32_t start[kSelectBins];
  std::uint32_t total = 0;
  int last_bin = kSelectBins - 1;
  for (int bin = 0; bin < kSelectBins; ++bin) {
    start[bin] = total;
    total += count[bin];
    if (total >= k) {
      last_bin = bin;
      break;
    }
  }
  for (int bin = last_bin + 1; bin < kSelectBins; ++bin) start[bin] = total;  // beyond: never read back
  std::uint32_t fill[kSelectBins];
  std::copy(start, start + kSelectBins, fill);
  for (std::size_t i = 0; i < kept; ++i) out[fill[bins[i]]++] = keys[i];  // keys past bin B land after index total
  // Bin B holds the k-th key: sort it (a nth_element when it is large) so its smallest keys come first.
  std::uint64_t* b_first = out + start[last_bin];
  std::uint64_t* b_last = out + total;
  const std::size_t need = k - start[last_bin];
  if (b_last - b_first > 16) {
    std::nth_element(b_first, b_first + (need - 1), b_last);
    if (sorted) std::sort(b_first, b_first + need);
  } else {
    sort_short_run(b_first, b_last);
  }
  if (sorted)
    for (int bin = 0; bin < last_bin; ++bin) sort_short_run(out + start[bin], out + start[bin] + count[bin]);
}

/// The k nearest neighbours (k <= indexed points) of every point of one leaf, passed to
/// emit(input index, neighbours, count). Exact: a point's survivors are all points within its bound b, so
/// when there are at least k of them its k smallest (distance, index) pairs are among them whatever b was;
/// with fewer (a bound lost to rounding) the point falls back to the ordinary search.
template <int Dim, class Emit>
void self_knn_leaf(const FlatTree<Dim>& t, const FlatNode& leaf, std::size_t k, bool sorted, SelfKnnScratch<Dim>& s, Emit&& emit) {
  const std::uint32_t first = leaf.a, m = leaf.b & ~kLeaf;
  const float* pts = t.coords.data() + std::size_t(first) * Dim;
  Box<Dim> box = Box<Dim>::empty();
  for (std::uint32_t j = 0; j < m; ++j) box.add(pts + std::size_t(j) * Dim);
  // Representative: the point nearest the centre of the leaf's box; its exact k-th distance bounds the others.
  float centre[Dim];
  for (int a = 0; a < Dim; ++a) centre[a] = 0.5f * (box.lo[a] + box.hi[a]);
  std::uint32_t rep = 0;
  float best = std::numeric_limits<float>::infinity();
  for (std::uint32_t j = 0; j < m; ++j) {
    const float d = squared_distance<Dim>(centre, pts + std::size_t(j) * Dim);
    if (d < best) best = d, rep = j;
  }
  if (s.result.size() < k) s.result.resize(k);
  const float* q_rep = pts + std::size_t(rep) * Dim;
  // An exact search, first within `seed` (so far points are never inserted), again unbounded if that
  // found fewer than k.
  auto search_one = [&](const float* q, float seed) {
    auto gaps = root_gaps<Dim>(t, q);
    if (seed < std::numeric_limits<float>::infinity()) {
      KnnState st(s.result.data(), k, seed);
      if (lower_bound<Dim>(gaps) <= seed) knn_search<Dim>(t, 0, q, gaps, st);
      if (st.finish() == k) return k;
    }
    KnnState st(s.result.data(), k, std::numeric_limits<float>::infinity());
    knn_search<Dim>(t, 0, q, gaps, st);
    return st.finish();
  };
  // Seed of the representative: the triangle bound through the points of the previous leaf (usually
  // adjacent in space), whose k-th distances are known.
  float seed = std::numeric_limits<float>::infinity();
  for (std::size_t j = 0; j < s.prev_count; ++j) {
    const float r = s.prev_radius[j] + std::sqrt(squared_distance<Dim>(q_rep, s.prev_points.data() + j * Dim));
    seed = std::min(seed, r * r * 1.00001f);
  }
  emit(t.ids[first + rep], s.result.data(), search_one(q_rep, seed));
  const float r_rep = std::sqrt(s.result[k - 1].squared_distance);
  if (m == 1) {
    s.prev_points.assign(pts, pts + Dim);
    s.prev_radius.assign(1, r_rep);
    s.prev_count = 1;
    return;
  }
  // Bound of each point: (r_rep + |q - rep|)^2 (triangle inequality), slightly widened against rounding.
  // (Also taking the bounds through the previous leaf's points cut the survivors by 7 % but cost more.)
  if (s.bounds.size() < m) s.bounds.resize(m);
  float g2 = 0.0f;
  for (std::uint32_t j = 0; j < m; ++j) {
    const float r = r_rep + std::sqrt(squared_distance<Dim>(pts + std::size_t(j) * Dim, q_rep));
    s.bounds[j] = r * r * 1.00001f;
    g2 = std::max(g2, s.bounds[j]);
  }
  s.prev_points.assign(pts, pts + std::size_t(m) * Dim);
  s.prev_radius.resize(m);
  s.prev_count = m;
  s.prev_radius[rep] = r_rep;
  s.count = 0;
  std::array<float, Dim> gaps{};  // the box lies inside the root cell
  gather_near_box<Dim>(t, 0, box, gaps, g2, s);

  const std::size_t n = s.count;
  float* dist = s.dist.data();
  std::uint64_t* keys = s.keys.data();
  const Index* ids = s.id.data();
  for (std::uint32_t j = 0; j < m; ++j) {
    if (j == rep) continue;
    const float* q = pts + std::size_t(j) * Dim;
    // Distances to all candidates (summed axis after axis, as squared_distance), then the survivors.
    for (std::size_t i = 0; i < n; ++i) {
      float d = 0.0f;
      for (int a = 0; a < Dim; ++a) {
        const float diff = q[a] - s.coord[std::size_t(a)][i];
        d += diff * diff;
      }
      dist[i] = d;
    }
    const float b = s.bounds[j];
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i) {
      keys[kept] = rank_key(dist[i], ids[i]);
      kept += dist[i] <= b ? 1 : 0;
    }
    if (kept < k) {
      emit(t.ids[first + j], s.result.data(), search_one(q, std::numeric_limits<float>::infinity()));
      s.prev_radius[j] = std::sqrt(s.result[k - 1].squared_distance);
      continue;
    }
    std::uint64_t* chosen = s.chosen.data();
    select_smallest(keys, kept, k, b, sorted, s.bins.data(), chosen);
    for (std::size_t i = 0; i < k; ++i)
      s.result[i] = Neighbor{Index(chosen[i]), std::bit_cast<float>(std::uint32_t(chosen[i] >> 32))};
    emit(t.ids[first + j], s.result.data(), k);
    s.prev_radius[j] = std::sqrt(s.result[k - 1].squared_distance);
  }
}

constexpr std::size_t kSelfLeafGrain = 32;  // leaves per parallel chunk (~500 queries; each chunk starts unseeded)

/// Runs self_knn_leaf over every leaf, in parallel over fixed chunks of leaves (in leaf order).
template <int Dim, class Emit>
void self_knn_all(const FlatTree<Dim>& t, std::size_t k, bool sorted, int num_threads, Emit&& emit) {
  if (k == 0 || t.nodes.empty()) return;
  std::vector<std::uint32_t> leaves;  // depth-first node order = leaf order
  for (std::uint32_t i = 0; i < std::uint32_t(t.nodes.size()); ++i)
    if (t.nodes[i].b & kLeaf) leaves.push_back(i);
  parallel_for(
      leaves.size(),
      [&](std::size_t b, std::size_t e) {
        SelfKnnScratch<Dim> s;
        s.make_room(1024);
        for (std::size_t l = b; l < e; ++l) self_knn_leaf<Dim>(t, t.nodes[leaves[l]], k, sorted, s, emit);
      },
      {num_threads, kSelfLeafGrain});
}

/// Appends the leaves of the subtree at `node` whose tight box is within squared distance g2 of `box`
/// (`gaps`: per-axis gaps from the box to the subtree's cell), as in gather_near_box.
template <int Dim>
void gather_leaves_near_box(const FlatTree<Dim>& t, std::uint32_t node, const Box<Dim>& box, std::array<float, Dim>& gaps, float g2,
                            std::vector<std::uint32_t>& leaves) {
  const FlatNode& nd = t.nodes[node];
  if (nd.b & kLeaf) {
    const float* lb = t.leaf_boxes.data() + std::size_t(leaf_ordinal(nd)) * 2 * Dim;
    float near = 0.0f;
    for (int a = 0; a < Dim; ++a) {
      const float gn = std::max(std::max(box.lo[a] - lb[Dim + a], lb[a] - box.hi[a]), 0.0f);
      near += gn * gn;
    }
    if (near <= g2) leaves.push_back(node);
    return;
  }
  const int axis = int(nd.b);
  const float old = gaps[axis];
  gaps[axis] = std::max(old, box.lo[axis] - nd.lo);  // first child: coordinates <= lo
  if (lower_bound<Dim>(gaps) <= g2) gather_leaves_near_box<Dim>(t, node + 1, box, gaps, g2, leaves);
  gaps[axis] = std::max(old, nd.hi - box.hi[axis]);  // second child: coordinates >= hi
  if (lower_bound<Dim>(gaps) <= g2) gather_leaves_near_box<Dim>(t, nd.a, box, gaps, g2, leaves);
  gaps[axis] = old;
}

/// near[l] = squared distance from q to box l of the SoA boxes lo / hi (the same sum as leaf_box_distance).
template <int Dim>
void leaf_box_distances(const std::array<std::vector<float>, Dim>& lo, const std::array<std::vector<float>, Dim>& hi, const float* q,
                        std::size_t n, float* __restrict near) {
  for (std::size_t l = 0; l < n; ++l) near[l] = 0.0f;
  for (int a = 0; a < Dim; ++a) {  // axis by axis, as lower_bound sums them
    const float* __restrict lo_a = lo[std::size_t(a)].data();
    const float* __restrict hi_a = hi[std::size_t(a)].data();
    const float qa = q[a];
    for (std::size_t l = 0; l < n; ++l) {
      // max(x, 0) = (x + |x|) / 2 exactly, and at most one of the two gaps is positive (lo <= hi): the gap
      // of leaf_box_distance without a branch, so the loop vectorizes.
      const float below = lo_a[l] - qa, above = qa - hi_a[l];
      const float g = 0.5f * (below + std::fabs(below)) + 0.5f * (above + std::fabs(above));
      near[l] += g * g;
    }
  }
}

// Coherent batch hybrid search (KdTreeT::hybrid_coherent): the queries of a group of consecutive (so nearby)
// queries share one gather of the target points near their box, the way knn_self shares one per leaf.
constexpr std::size_t kCoherentGroup = 16;  // queries per group (8, 24 and 32 were no faster on the bunny pairs)
constexpr float kCoherentOutlier = 4.0f;    // a bound above 4x the group's median (2x in distance) searches alone
constexpr float kCoherentSpread = 4.0f;     // a box wider than 2x the median bound's distance: no shared gather

/// Largest squared distance from q to the k points at leaf-order positions pos[0 .. k): k distinct points
/// lie within it, so it bounds q's k-th nearest distance.
template <int Dim>
inline float farthest_of(const FlatTree<Dim>& t, const float* q, const std::uint32_t* pos, std::size_t k) {
  float far = 0.0f;
  for (std::size_t c = 0; c < k; ++c) far = std::max(far, squared_distance<Dim>(q, t.coords.data() + std::size_t(pos[c]) * Dim));
  return far;
}

/// Answers queries [0, n) in groups; see KdTreeT::hybrid_coherent. Exact for any hint: a query keeps the k
/// smallest (distance, index) pairs among the points within its bound b <= r2; when at least k lie there
/// they are its k nearest, when fewer lie there and b = r2 they are all it has, otherwise (a hint that was
/// too small) it falls back to the ordinary search.
template <int Dim>
void coherent_hybrid(const FlatTree<Dim>& t, const Eigen::Matrix<float, Dim, 1>* queries, std::size_t n, float r2, std::size_t k,
                     std::size_t stride, Neighbor* out, std::uint32_t* counts, const float* hints) {
  std::vector<std::uint32_t> leaves;  // the gathered leaves of a group, their tight boxes (SoA) and distances
  std::array<std::vector<float>, Dim> leaf_lo, leaf_hi;
  std::vector<float> leaf_near;
  std::array<float, kCoherentGroup> bound{};
  std::array<std::uint32_t, kCoherentGroup> member{};
  std::array<float, kCoherentGroup> sorted_bounds{};
  // Leaf-order positions of the representative's, the previous and the current query's neighbours.
  std::vector<std::uint32_t> rep_pos(k), prev_pos(k), cur_pos(k);
  // An exact search of one query, first within its bound b (so far points are never inserted), again
  // within the radius if that found fewer than k.
  auto search_one = [&](const float* q, float b, Neighbor* o, std::uint32_t* pos) -> std::uint32_t {
    auto gaps = root_gaps<Dim>(t, q);
    const float lb = lower_bound<Dim>(gaps);
    if (b < r2) {
      KnnStateWithPositions st(o, pos, k, b);
      if (lb <= b) knn_search<Dim>(t, 0, q, gaps, st);
      if (st.finish() == k) return std::uint32_t(k);
    }
    KnnStateWithPositions st(o, pos, k, r2);
    if (lb <= r2) knn_search<Dim>(t, 0, q, gaps, st);
    return std::uint32_t(st.finish());
  };
  for (std::size_t g0 = 0; g0 < n; g0 += kCoherentGroup) {
    const std::size_t g1 = std::min(n, g0 + kCoherentGroup);
    std::size_t m = 0;
    for (std::size_t i = g0; i < g1; ++i) {
      counts[i] = 0;
      if (!queries[i].allFinite()) continue;
      const float h = hints ? hints[i] : std::numeric_limits<float>::infinity();
      bound[m] = h < r2 ? h : r2;  // NaN hints count as none
      member[m++] = std::uint32_t(i);
    }
    if (m == 0) continue;
    Box<Dim> box = Box<Dim>::empty();
    for (std::size_t j = 0; j < m; ++j) box.add(queries[member[j]].data());
    if (m > 1) {
      // Representative: the query nearest the centre of the group's box. Its exact answer bounds every
      // other query's k-th distance by the distance to the farthest of its k neighbours.
      float centre[Dim];
      for (int a = 0; a < Dim; ++a) centre[a] = 0.5f * (box.lo[a] + box.hi[a]);
      std::size_t rep = 0;
      float best = std::numeric_limits<float>::infinity();
      for (std::size_t j = 0; j < m; ++j) {
        const float d = squared_distance<Dim>(centre, queries[member[j]].data());
        if (d < best) best = d, rep = j;
      }
      const std::uint32_t qi = member[rep];
      Neighbor* o = out + std::size_t(qi) * stride;
      counts[qi] = search_one(queries[qi].data(), bound[rep], o, rep_pos.data());
      if (counts[qi] == k) {
        for (std::size_t j = 0; j < m; ++j)
          bound[j] = std::min(bound[j], farthest_of<Dim>(t, queries[member[j]].data(), rep_pos.data(), k));
      }
      for (std::size_t j = rep; j + 1 < m; ++j) {  // keep the visiting order
        member[j] = member[j + 1];
        bound[j] = bound[j + 1];
      }
      --m;
    }
    // Queries whose bound is far above the group's median search alone, so they do not widen the gather.
    std::copy(bound.begin(), bound.begin() + std::ptrdiff_t(m), sorted_bounds.begin());
    std::nth_element(sorted_bounds.begin(), sorted_bounds.begin() + std::ptrdiff_t(m / 2), sorted_bounds.begin() + std::ptrdiff_t(m));
    const float limit = sorted_bounds[m / 2] * kCoherentOutlier;
    std::size_t core = 0;
    for (std::size_t j = 0; j < m; ++j) {
      const std::uint32_t qi = member[j];
      if (bound[j] > limit || m == 1) {
        counts[qi] = search_one(queries[qi].data(), bound[j], out + std::size_t(qi) * stride, cur_pos.data());
      } else {
        member[core] = qi;
        bound[core++] = bound[j];
      }
    }
    if (core == 0) continue;
    box = Box<Dim>::empty();
    float g2 = 0.0f;
    for (std::size_t j = 0; j < core; ++j) {
      box.add(queries[member[j]].data());
      g2 = std::max(g2, bound[j]);
    }
    float extent = 0.0f;
    for (int a = 0; a < Dim; ++a) extent = std::max(extent, box.hi[a] - box.lo[a]);
    if (extent * extent > kCoherentSpread * sorted_bounds[m / 2]) {
      // The queries lie far apart for their bounds: each would use little of a shared gather, so each
      // searches alone, bounded through the previous query's answer.
      bool have_prev = false;
      for (std::size_t j = 0; j < core; ++j) {
        const std::uint32_t qi = member[j];
        const float* q = queries[qi].data();
        const float b = have_prev ? std::min(bound[j], farthest_of<Dim>(t, q, prev_pos.data(), k)) : bound[j];
        counts[qi] = search_one(q, b, out + std::size_t(qi) * stride, cur_pos.data());
        have_prev = counts[qi] == k;
        if (have_prev) std::swap(prev_pos, cur_pos);
      }
      continue;
    }
    // Every point within a query's bound of it lies in a leaf within g2 of the box (rounding is monotonic).
    leaves.clear();
    std::array<float, Dim> gaps{};
    gather_leaves_near_box<Dim>(t, 0, box, gaps, g2, leaves);
    for (auto& v : leaf_lo) v.resize(leaves.size());
    for (auto& v : leaf_hi) v.resize(leaves.size());
    leaf_near.resize(leaves.size());
    for (std::size_t l = 0; l < leaves.size(); ++l) {
      const float* lb = t.leaf_boxes.data() + std::size_t(leaf_ordinal(t.nodes[leaves[l]])) * 2 * Dim;
      for (int a = 0; a < Dim; ++a) {
        leaf_lo[std::size_t(a)][l] = lb[a];
        leaf_hi[std::size_t(a)][l] = lb[Dim + a];
      }
    }
    bool have_prev = false;  // prev_pos holds the k neighbours of the query answered last (close by)
    for (std::size_t j = 0; j < core; ++j) {
      const std::uint32_t qi = member[j];
      const float* q = queries[qi].data();
      // The previous query's k neighbours are k distinct points, so they bound this query's k-th distance
      // too; they lie within bound[j] <= g2 of it when the bound they give is smaller, so were gathered.
      const float b = have_prev ? std::min(bound[j], farthest_of<Dim>(t, q, prev_pos.data(), k)) : bound[j];
      Neighbor* o = out + std::size_t(qi) * stride;
      // The gathered leaves searched like the tree's: a leaf whose tight box is beyond the bound is skipped.
      // Box distances of all leaves at once (SoA, vectorizes), then the nearest leaf first and the others
      // nearest-first by rounds (those within a quarter of the bound, then all), as the tree's descent
      // would, so the bound tightens before the farther leaves are tested.
      const std::size_t nl = leaves.size();
      leaf_box_distances<Dim>(leaf_lo, leaf_hi, q, nl, leaf_near.data());
      KnnStateWithPositions st(o, cur_pos.data(), k, b);
      std::size_t nearest = 0;
      for (std::size_t l = 1; l < nl; ++l) nearest = leaf_near[l] < leaf_near[nearest] ? l : nearest;
      if (nl > 0 && leaf_near[nearest] <= st.bound) {
        scan_leaf<Dim>(t, t.nodes[leaves[nearest]], q, st);
        leaf_near[nearest] = std::numeric_limits<float>::quiet_NaN();  // done: NaN fails every test below
      }
      for (std::size_t l = 0; l < nl; ++l)
        if (leaf_near[l] <= 0.25f * st.bound) {
          scan_leaf<Dim>(t, t.nodes[leaves[l]], q, st);
          leaf_near[l] = std::numeric_limits<float>::quiet_NaN();
        }
      for (std::size_t l = 0; l < nl; ++l)
        if (leaf_near[l] <= st.bound) scan_leaf<Dim>(t, t.nodes[leaves[l]], q, st);
      const std::size_t found = st.finish();
      counts[qi] = found == k || !(b < r2) ? std::uint32_t(found) : search_one(q, r2, o, cur_pos.data());
      have_prev = counts[qi] == k;
      if (have_prev) std::swap(prev_pos, cur_pos);
    }
  }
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
  flat.leaf_boxes.reserve(2 * Dim * (2 * finite / std::size_t(settings.leaf_size) + 1));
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
void KdTreeT<Dim>::radius_unsorted(const Point& query, float radius, std::vector<Neighbor>& out) const {
  out.clear();
  if (!(radius >= 0.0f) || !impl_->searchable(query)) return;
  const float r2 = radius * radius;
  auto gaps = root_gaps<Dim>(impl_->flat, query.data());
  if (lower_bound<Dim>(gaps) <= r2) radius_search<Dim>(impl_->flat, 0, query.data(), gaps, r2, out);
}

template <int Dim>
void KdTreeT<Dim>::radius(const Point& query, float radius, std::vector<Neighbor>& out) const {
  radius_unsorted(query, radius, out);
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

/// Runs `query(i, scratch, capacity) -> count` for every query i = order[o] (i = o without an order) into fixed
/// per-query slots, then compacts into CSR in query order. For answers of unknown size below a bound (hybrid).
template <class Query>
NeighborLists bounded_batch(std::size_t num_queries, std::size_t capacity, int num_threads, const std::vector<std::uint32_t>& order,
                            Query&& query) {
  NeighborLists lists;
  lists.offsets.assign(num_queries + 1, 0);
  internal::LargeBuffer<Neighbor> slots(num_queries * capacity);  // not zero-filled: each query writes its own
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
  internal::resize_with_huge_pages(lists.indices, lists.offsets.back());
  internal::resize_with_huge_pages(lists.squared_distances, lists.offsets.back());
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

/// CSR lists whose query i holds exactly `per_query` neighbours when answered(i), none otherwise.
template <class Answered>
NeighborLists fixed_size_lists(std::size_t num_queries, std::size_t per_query, Answered&& answered) {
  NeighborLists lists;
  lists.offsets.resize(num_queries + 1);
  lists.offsets[0] = 0;
  for (std::size_t i = 0; i < num_queries; ++i) lists.offsets[i + 1] = lists.offsets[i] + (answered(i) ? per_query : 0);
  internal::resize_with_huge_pages(lists.indices, lists.offsets.back());
  internal::resize_with_huge_pages(lists.squared_distances, lists.offsets.back());
  return lists;
}

inline void store(NeighborLists& lists, std::size_t query, const Neighbor* nb, std::size_t count) {
  std::uint32_t* idx = lists.indices.data() + lists.offsets[query];
  float* sq = lists.squared_distances.data() + lists.offsets[query];
  for (std::size_t j = 0; j < count; ++j) {
    idx[j] = nb[j].index;
    sq[j] = nb[j].squared_distance;
  }
}

}  // namespace

template <int Dim>
NeighborLists KdTreeT<Dim>::knn_batch(const std::vector<Point>& queries, std::size_t k) const {
  const auto& pts = impl_->points;
  if (!queries.empty() && queries.size() == pts.size() &&
      (queries.data() == pts.data() || std::memcmp(queries.data(), pts.data(), queries.size() * sizeof(Point)) == 0))
    return knn_self(k);  // the same bits: the same answers, from the leaf-by-leaf path
  // Every answered query gets exactly min(k, indexed) neighbours, so the lists are laid out up front and
  // each query writes its own slice directly.
  const std::size_t cap = std::min(k, impl_->indexed());
  NeighborLists lists = fixed_size_lists(queries.size(), cap, [&](std::size_t i) { return cap > 0 && impl_->searchable(queries[i]); });
  if (cap == 0) return lists;
  const std::vector<std::uint32_t> order = visit_order<Dim>(queries);
  parallel_for(
      queries.size(),
      [&](std::size_t b, std::size_t e) {
        std::vector<Neighbor> scratch(cap);
        for (std::size_t o = b; o < e; ++o) {
          const std::size_t i = order.empty() ? o : order[o];
          if (lists.count(i) == 0) continue;
          store(lists, i, scratch.data(), knn(queries[i], cap, scratch.data()));
        }
      },
      {settings_.num_threads, kQueryGrain});
  return lists;
}

template <int Dim>
NeighborLists KdTreeT<Dim>::knn_self(std::size_t k) const {
  const std::size_t cap = std::min(k, impl_->indexed());
  const auto& pts = impl_->points;
  // Non-finite points (not indexed) keep empty lists.
  NeighborLists lists = fixed_size_lists(pts.size(), cap, [&](std::size_t i) { return cap > 0 && pts[i].allFinite(); });
  self_knn_all<Dim>(impl_->flat, cap, true, settings_.num_threads,
                    [&](Index query, const Neighbor* nb, std::size_t count) { store(lists, query, nb, count); });
  return lists;
}

template <int Dim>
void KdTreeT<Dim>::knn_self_each(std::size_t k, const SelfNeighborVisitor& visit, const SelfKnnOptions& options) const {
  const std::size_t cap = std::min(k, impl_->indexed());
  const int threads = options.num_threads < 0 ? settings_.num_threads : options.num_threads;
  self_knn_all<Dim>(impl_->flat, cap, options.sorted, threads,
                    [&](Index query, const Neighbor* nb, std::size_t count) { visit(query, nb, count); });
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
  internal::resize_with_huge_pages(lists.indices, lists.offsets.back());
  internal::resize_with_huge_pages(lists.squared_distances, lists.offsets.back());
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
void KdTreeT<Dim>::hybrid_coherent(const Point* queries, std::size_t count, float radius, std::size_t max_k, Neighbor* out,
                                   std::uint32_t* counts, const float* bound_hints) const {
  const std::size_t k = std::min(max_k, impl_->indexed());
  if (k == 0 || !(radius >= 0.0f)) {
    std::fill(counts, counts + count, 0u);
    return;
  }
  coherent_hybrid<Dim>(impl_->flat, queries, count, radius * radius, k, max_k, out, counts, bound_hints);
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
