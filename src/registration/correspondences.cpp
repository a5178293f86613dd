// Descriptor-space nearest neighbours with the mutual filter (reciprocity test of Zhou, Park & Koltun
// 2016, Sec. 3.1), and the fitness / rmse score of an alignment.
//
// Why a brute-force scan and not a k-d tree: in 33 dimensions a k-d tree over ~2k FPFH vectors visits
// most leaves anyway (the curse of dimensionality), so nanoflann spent ~25 ms per direction on a bunny
// pair. One blocked scan over all (source, target) pairs computes each squared distance once and
// yields both directions (row minima: source -> target, column minima: target -> source), in a few
// milliseconds. It is exact: every distance is the sequential sum over the 33 bins in float (each SIMD
// lane holds one pair, lanes never mix), and ties go to the smallest index, so the answer does not
// depend on the thread count. CPUs with AVX2 + FMA fuse each square-and-add (one rounding instead of
// two), so the last bit of a distance can differ from the baseline build on older CPUs.
#include "rpk/registration/correspondences.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <tuple>

#include "rpk/core/error.hpp"
#include "rpk/core/parallel.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::registration {
namespace {

constexpr std::size_t kDims = std::tuple_size_v<FpfhDescriptor>;  // 33
constexpr std::size_t kLanes = 8;         // targets per block (one AVX register of floats)
constexpr std::size_t kRowsPerStep = 4;   // source rows sharing each loaded target block
constexpr float kPadding = 1e15f;         // padded target lanes: squared distance ~3e31, never a minimum

typedef float Vec8f __attribute__((vector_size(32)));
typedef std::int32_t Vec8i __attribute__((vector_size(32)));

bool is_zero(const FpfhDescriptor& d) {
  for (float x : d)
    if (x != 0.0f) return false;
  return true;
}

/// Indices of the non-empty descriptors.
std::vector<std::uint32_t> non_empty(const std::vector<FpfhDescriptor>& d) {
  std::vector<std::uint32_t> ids;
  ids.reserve(d.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    if (!is_zero(d[i])) ids.push_back(std::uint32_t(i));
  return ids;
}

/// Target descriptors transposed into blocks of kLanes: block b holds bin c of targets 8b..8b+7 at
/// [(b * kDims + c) * kLanes + lane], so one vector load gives one bin of eight targets.
std::vector<float> pack_blocks(const std::vector<FpfhDescriptor>& d, const std::vector<std::uint32_t>& ids) {
  const std::size_t blocks = (ids.size() + kLanes - 1) / kLanes;
  std::vector<float> out(blocks * kDims * kLanes, kPadding);
  for (std::size_t j = 0; j < ids.size(); ++j)
    for (std::size_t c = 0; c < kDims; ++c) out[((j / kLanes) * kDims + c) * kLanes + j % kLanes] = d[ids[j]][c];
  return out;
}

/// Rows [row_begin, row_end) of the packed queries (kDims floats each) against every target block:
/// row_best_* get each row's nearest target (squared distance, target position), col_best_* (one per
/// padded target, preset by the caller) are lowered to the nearest row seen so far. Ties keep the
/// smaller index: lanes see targets in increasing order and rows come in increasing order, both with a
/// strict comparison. Inlined into an AVX2 + FMA build and a baseline build (scan_rows below).
__attribute__((always_inline)) inline void scan_rows_body(const float* queries, std::size_t row_begin, std::size_t row_end,
                                                          const float* blocks, std::size_t num_blocks, float* row_best_d,
                                                          std::int32_t* row_best_j, float* col_best_d, std::int32_t* col_best_i) {
  const float inf = std::numeric_limits<float>::infinity();
  for (std::size_t i0 = row_begin; i0 < row_end; i0 += kRowsPerStep) {
    const std::size_t rows = std::min(kRowsPerStep, row_end - i0);
    const float* q[kRowsPerStep];
    for (std::size_t r = 0; r < kRowsPerStep; ++r) q[r] = queries + (i0 + std::min(r, rows - 1)) * kDims;
    Vec8f best_d[kRowsPerStep];
    Vec8i best_j[kRowsPerStep];
    for (std::size_t r = 0; r < kRowsPerStep; ++r) {
      best_d[r] = Vec8f{} + inf;
      best_j[r] = Vec8i{} - 1;
    }
    Vec8i lane_j = {0, 1, 2, 3, 4, 5, 6, 7};
    for (std::size_t b = 0; b < num_blocks; ++b, lane_j += std::int32_t(kLanes)) {
      const float* blk = blocks + b * kDims * kLanes;
      Vec8f acc[kRowsPerStep] = {};
      for (std::size_t c = 0; c < kDims; ++c) {
        Vec8f t;
        std::memcpy(&t, blk + c * kLanes, sizeof(t));
        for (std::size_t r = 0; r < kRowsPerStep; ++r) {
          const Vec8f diff = q[r][c] - t;
          acc[r] += diff * diff;
        }
      }
      Vec8f cd;
      Vec8i ci;
      std::memcpy(&cd, col_best_d + b * kLanes, sizeof(cd));
      std::memcpy(&ci, col_best_i + b * kLanes, sizeof(ci));
      for (std::size_t r = 0; r < rows; ++r) {
        const Vec8i row_closer = acc[r] < best_d[r];
        best_d[r] = row_closer ? acc[r] : best_d[r];
        best_j[r] = row_closer ? lane_j : best_j[r];
        const Vec8i col_closer = acc[r] < cd;
        cd = col_closer ? acc[r] : cd;
        ci = col_closer ? (Vec8i{} + std::int32_t(i0 + r)) : ci;
      }
      std::memcpy(col_best_d + b * kLanes, &cd, sizeof(cd));
      std::memcpy(col_best_i + b * kLanes, &ci, sizeof(ci));
    }
    for (std::size_t r = 0; r < rows; ++r) {
      float d = inf;
      std::int32_t j = -1;
      for (std::size_t l = 0; l < kLanes; ++l) {
        const std::int32_t lj = best_j[r][l];
        if (lj < 0) continue;
        if (best_d[r][l] < d || (best_d[r][l] == d && lj < j)) {
          d = best_d[r][l];
          j = lj;
        }
      }
      row_best_d[i0 + r] = d;
      row_best_j[i0 + r] = j;
    }
  }
}

__attribute__((target("avx2,fma"))) void scan_rows_avx2_fma(const float* queries, std::size_t row_begin, std::size_t row_end,
                                                             const float* blocks, std::size_t num_blocks, float* row_best_d,
                                                             std::int32_t* row_best_j, float* col_best_d, std::int32_t* col_best_i) {
  scan_rows_body(queries, row_begin, row_end, blocks, num_blocks, row_best_d, row_best_j, col_best_d, col_best_i);
}

void scan_rows_baseline(const float* queries, std::size_t row_begin, std::size_t row_end, const float* blocks,
                        std::size_t num_blocks, float* row_best_d, std::int32_t* row_best_j, float* col_best_d,
                        std::int32_t* col_best_i) {
  scan_rows_body(queries, row_begin, row_end, blocks, num_blocks, row_best_d, row_best_j, col_best_d, col_best_i);
}

/// The AVX2 + FMA build where the CPU has it (8 pairs per instruction, the square-and-add fused), else
/// the baseline (SSE2 pairs of 4).
using ScanRows = void (*)(const float*, std::size_t, std::size_t, const float*, std::size_t, float*, std::int32_t*, float*,
                          std::int32_t*);
ScanRows select_scan_rows() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? &scan_rows_avx2_fma : &scan_rows_baseline;
}

}  // namespace

std::vector<Correspondence> match_features(const std::vector<FpfhDescriptor>& source, const std::vector<FpfhDescriptor>& target,
                                           const FeatureMatchSettings& settings) {
  if (source.empty() || target.empty()) throw InvalidArgument("match_features: a descriptor set is empty");
  std::vector<Correspondence> out;
  const std::vector<std::uint32_t> sid = non_empty(source), tid = non_empty(target);
  if (sid.empty() || tid.empty()) return out;
  const std::size_t ns = sid.size(), nt = tid.size();
  std::vector<float> queries(ns * kDims);
  for (std::size_t i = 0; i < ns; ++i) std::memcpy(&queries[i * kDims], source[sid[i]].data(), kDims * sizeof(float));
  const std::vector<float> blocks = pack_blocks(target, tid);
  const std::size_t num_blocks = blocks.size() / (kDims * kLanes), padded = num_blocks * kLanes;
  static const ScanRows scan_rows = select_scan_rows();

  // Row chunks fixed by the input size alone (not the thread count), at most kMaxChunks so the per-chunk
  // column minima stay small (64 x targets); merged in chunk order below so ties still go to the
  // smallest source index.
  constexpr std::size_t kMinChunkRows = 64, kMaxChunks = 64;
  const std::size_t chunk_rows = std::max(kMinChunkRows, (ns + kMaxChunks - 1) / kMaxChunks);
  const std::size_t chunks = (ns + chunk_rows - 1) / chunk_rows;
  std::vector<float> row_d(ns);
  std::vector<std::int32_t> row_j(ns);
  std::vector<float> col_d(settings.mutual ? chunks * padded : padded, std::numeric_limits<float>::infinity());
  std::vector<std::int32_t> col_i(col_d.size(), -1);
  parallel_for(
      chunks,
      [&](std::size_t cb, std::size_t ce) {
        std::vector<float> scratch_d;
        std::vector<std::int32_t> scratch_i;
        for (std::size_t c = cb; c < ce; ++c) {
          float* cd = col_d.data();
          std::int32_t* ci = col_i.data();
          if (settings.mutual) {
            cd += c * padded;
            ci += c * padded;
          } else {  // columns unused: a per-call scratch keeps chunks from sharing memory
            scratch_d.assign(padded, std::numeric_limits<float>::infinity());
            scratch_i.assign(padded, -1);
            cd = scratch_d.data();
            ci = scratch_i.data();
          }
          scan_rows(queries.data(), c * chunk_rows, std::min(ns, (c + 1) * chunk_rows), blocks.data(), num_blocks, row_d.data(),
                    row_j.data(), cd, ci);
        }
      },
      {settings.num_threads, 1});
  if (settings.mutual)
    for (std::size_t c = 1; c < chunks; ++c)
      for (std::size_t j = 0; j < nt; ++j)
        if (col_d[c * padded + j] < col_d[j]) {
          col_d[j] = col_d[c * padded + j];
          col_i[j] = col_i[c * padded + j];
        }
  for (std::size_t i = 0; i < ns; ++i) {
    const std::int32_t j = row_j[i];
    if (j < 0 || std::size_t(j) >= nt) continue;  // NaN descriptors compare false: no neighbour
    if (settings.mutual && col_i[std::size_t(j)] != std::int32_t(i)) continue;
    out.push_back({sid[i], tid[std::size_t(j)], std::sqrt(row_d[i])});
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
