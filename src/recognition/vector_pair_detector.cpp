// Vector-pair matching (thesis seed 003, chapter 2, section on matching): scene normals and curvature,
// high-curvature reference points S* (Eq. 2.8), Q1 / Q2 on spheres of radius l1, l2 around each P (k-d
// tree shell search) at angle theta, descriptor hash lookup, pose from two orthonormal frames
// (Eq. 2.9-2.10), translation voting grid and rotation clustering, visibility-aware alignment score over
// model points facing the sensor (Eq. 2.15-2.17), ICP refinement (rpk::registration::icp), NMS.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>
#include "internal/pair_frame.hpp"
#include "internal/sphere_shell.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/registration/icp.hpp"
#include "rpk/registration/registration_target.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition {
namespace {

struct Vote {
  Isometry3d T;
  std::array<int, 3> cell;
};

std::vector<std::size_t> strided(std::size_t n, std::size_t k) {
  std::vector<std::size_t> out;
  if (n <= k) {
    out.resize(n);
    std::iota(out.begin(), out.end(), std::size_t(0));
  } else {
    for (std::size_t i = 0; i < k; ++i) out.push_back(i * n / k);
  }
  return out;
}

// Hash table key -> pair indices. Each pair is entered under its own bin and, per angle, the neighbouring
// bin on the nearer side, so scene descriptors just across a bin boundary still match.
std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> build_hash(const VectorPairModel& m) {
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> h;
  const int B = m.bins();
  for (std::size_t i = 0; i < m.pairs.size(); ++i) {
    std::uint32_t key;
    std::array<float, 3> ang;
    if (!vector_pair_key(m.pairs[i].points, m.pairs[i].normals, m.angle_step, key, &ang)) continue;
    std::array<std::array<int, 2>, 3> opts;
    for (int a = 0; a < 3; ++a) {
      const double x = ang[std::size_t(a)] / m.angle_step;
      const int q = std::clamp(int(x), 0, B - 1);
      const int other = (x - q < 0.5) ? q - 1 : q + 1;
      opts[std::size_t(a)] = {q, (other >= 0 && other < B) ? other : q};
    }
    std::vector<std::uint32_t> keys;
    for (int i0 : opts[0])
      for (int i1 : opts[1])
        for (int i2 : opts[2]) keys.push_back(std::uint32_t(i0 + B * (i1 + B * i2)));
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    for (auto k : keys) h[k].push_back(std::uint32_t(i));
  }
  return h;
}

struct Support {
  int facing = 0;
  int supported = 0;
};

// Visibility-aware alignment (Eq. 2.15-2.17): only model points whose normal faces the sensor count;
// a facing point is supported when a scene point lies within `gate` with a compatible normal.
Support alignment_support(const VectorPairModel& m, const Isometry3d& T, const KdTree& tree, const PointCloud& scene,
                          const Vector3f& sensor, float gate, float cos_normal, std::vector<std::size_t>* facing_idx) {
  Support s;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Vector3f t = T.translation().cast<float>();
  for (std::size_t i = 0; i < m.cloud.size(); ++i) {
    const Vector3f p = R * m.cloud.positions[i] + t;
    const Vector3f n = R * m.cloud.normals[i];
    if (n.dot((sensor - p).normalized()) <= 0.1f) continue;  // Eq. (2.16): back-facing points are not expected
    ++s.facing;
    if (facing_idx) facing_idx->push_back(i);
    Neighbor nb;
    if (tree.nearest(p, nb) && nb.squared_distance <= gate * gate && std::abs(scene.normals[nb.index].dot(n)) >= cos_normal)
      ++s.supported;
  }
  return s;
}

}  // namespace

DetectResult detect_vector_pairs(const PointCloud& scene_in, const std::vector<VectorPairModel>& models,
                                 const DetectSettings& s) {
  Timer timer;
  if (models.empty()) throw InvalidArgument("detect: no models given");
  const PointCloud finite = remove_non_finite(scene_in);
  if (finite.size() < 10) throw InvalidArgument("detect: scene has " + std::to_string(finite.size()) + " finite points (need >= 10)");
  double dmin = models[0].diameter;
  for (const auto& m : models) {
    if (m.pairs.empty() || m.cloud.empty()) throw InvalidArgument("detect: model '" + m.name + "' has no pairs or points");
    dmin = std::min(dmin, m.diameter);
  }
  // Units: a scene much smaller or larger than every model is almost always mm vs m.
  const double scene_size = bounding_box(finite).diagonal();
  for (const auto& m : models) {
    const double ratio = scene_size / m.diameter;
    if (ratio < 1.0 / s.unit_ratio_limit || ratio > s.unit_ratio_limit * 10.0)
      throw InvalidArgument("detect: scene size " + std::to_string(scene_size) + " vs model '" + m.name + "' diameter " +
                            std::to_string(m.diameter) + " (ratio " + std::to_string(ratio) +
                            "): mismatched units? (e.g. model in mm, scene in m)");
  }
  DetectResult result;
  VoxelDownsampleSettings vs;
  vs.voxel_size = float(s.scene_voxel * dmin);
  vs.num_threads = s.parallel.num_threads;
  PointCloud scene = voxel_downsample(finite, vs).cloud;
  scene.labels.clear();
  if (s.remove_dominant_plane && scene.size() >= 10) {
    // Bin floor: RANSAC plane with the most inliers; removed when it holds a large share of the scene.
    Rng rng(s.seed);
    const float gate_plane = float(s.plane_distance * vs.voxel_size);
    std::size_t best = 0;
    Vector3f best_n = Vector3f::UnitZ();
    float best_d = 0.0f;
    for (int it = 0; it < 200; ++it) {
      const auto id = rng.sample_indices(scene.size(), 3);
      const Vector3f a = scene.positions[id[0]], b = scene.positions[id[1]], c = scene.positions[id[2]];
      Vector3f n = (b - a).cross(c - a);
      if (n.norm() < 1e-12f) continue;
      n.normalize();
      const float d = -n.dot(a);
      std::size_t cnt = 0;
      for (const auto& p : scene.positions) cnt += std::abs(n.dot(p) + d) <= gate_plane;
      if (cnt > best) {
        best = cnt;
        best_n = n;
        best_d = d;
      }
    }
    if (double(best) >= s.plane_min_fraction * double(scene.size())) {
      std::vector<std::size_t> keep;
      for (std::size_t i = 0; i < scene.size(); ++i)
        if (std::abs(best_n.dot(scene.positions[i]) + best_d) > gate_plane) keep.push_back(i);
      scene = select(scene, keep);
      result.plane_points_removed = best;
    }
  }
  if (scene.size() < 10) {
    result.message = "no detections: scene has too few points after downsampling";
    return result;
  }
  const KdTree tree = build_kd_tree(scene);
  NormalSettings ns;
  ns.k = s.normal_neighbors;
  ns.orientation = NormalOrientation::toward_viewpoint;
  ns.viewpoint = s.sensor_position;
  ns.num_threads = s.parallel.num_threads;
  estimate_normals(scene, tree, ns);
  std::vector<char> valid(scene.size());
  for (std::size_t i = 0; i < scene.size(); ++i) valid[i] = scene.normals[i].allFinite();
  result.scene_points = scene.size();

  // S*: high-curvature points (Eq. 2.8), then evenly strided.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < scene.size(); ++i)
    if (valid[i] && std::isfinite(scene.curvatures[i]) && scene.curvatures[i] >= s.min_curvature) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scene.curvatures[a] > scene.curvatures[b]; });
  order.resize(std::size_t(s.curvature_fraction * double(order.size())));
  std::sort(order.begin(), order.end());
  std::vector<std::size_t> refs;
  for (std::size_t i : strided(order.size(), std::size_t(s.max_reference_points))) refs.push_back(order[i]);
  result.reference_points = refs.size();

  registration::RegistrationTargetSettings rts;
  rts.need_normals = true;
  rts.num_threads = s.parallel.num_threads;
  const registration::RegistrationTarget target(scene, rts);
  const float gate = float(s.inlier_distance * vs.voxel_size);
  const float cos_normal = float(std::cos(s.inlier_normal_angle));

  std::vector<Detection> candidates;
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    const VectorPairModel& m = models[mi];
    const auto hash = build_hash(m);
    std::vector<Isometry3d> model_frames(m.pairs.size(), Isometry3d::Identity());
    for (std::size_t i = 0; i < m.pairs.size(); ++i) internal::pair_frame(m.pairs[i].points, model_frames[i]);
    const float tol = float(m.shell_tolerance * m.diameter);
    const double cell = s.translation_cell * m.diameter;
    const Eigen::Vector3d c_model = m.centroid.cast<double>();

    std::vector<std::vector<Vote>> per_ref(refs.size());
    std::vector<std::size_t> triplets(refs.size(), 0);
    parallel_for(
        refs.size(),
        [&](std::size_t b, std::size_t e) {
          std::vector<Neighbor> nb;
          for (std::size_t r = b; r < e; ++r) {
            const std::size_t ip = refs[r];
            const Vector3f P = scene.positions[ip];
            const auto q1 = internal::sphere_shell(tree, P, m.l1, tol, nb, &valid);
            const auto q2 = internal::sphere_shell(tree, P, m.l2, tol, nb, &valid);
            std::vector<std::uint32_t> q2ok;
            for (std::size_t a : strided(q1.size(), std::size_t(s.candidates_per_shell))) {
              const Vector3f A = (scene.positions[q1[a]] - P).normalized();
              q2ok.clear();
              for (std::uint32_t j : q2) {
                const Vector3f Bv = (scene.positions[j] - P).normalized();
                const double ang = std::acos(std::clamp(double(A.dot(Bv)), -1.0, 1.0));
                if (std::abs(ang - m.theta) <= m.theta_tolerance) q2ok.push_back(j);
              }
              for (std::size_t jj : strided(q2ok.size(), std::size_t(s.q2_per_q1))) {
                const std::uint32_t j = q2ok[jj];
                const std::array<Vector3f, 3> pts{P, scene.positions[q1[a]], scene.positions[j]};
                const std::array<Vector3f, 3> nrm{scene.normals[ip], scene.normals[q1[a]], scene.normals[j]};
                std::uint32_t key;
                if (!vector_pair_key(pts, nrm, m.angle_step, key)) continue;
                ++triplets[r];
                const auto it = hash.find(key);
                if (it == hash.end()) continue;
                Isometry3d Fs;
                if (!internal::pair_frame(pts, Fs)) continue;
                for (std::uint32_t pi : it->second) {
                  const Isometry3d T = Fs * model_frames[pi].inverse();  // Eq. (2.10)
                  const Eigen::Vector3d c = T * c_model;
                  per_ref[r].push_back({T, {int(std::floor(c.x() / cell)), int(std::floor(c.y() / cell)), int(std::floor(c.z() / cell))}});
                }
              }
            }
          }
        },
        ParallelSettings{s.parallel.num_threads, 4});
    // Translation voting grid.
    std::map<std::array<int, 3>, std::vector<const Vote*>> grid;
    std::size_t matches = 0;
    for (const auto& v : per_ref)
      for (const auto& x : v) {
        grid[x.cell].push_back(&x);
        ++matches;
      }
    result.matches += matches;
    for (auto t : triplets) result.triplets += t;
    // Cells ranked by votes in their 3x3x3 neighbourhood would be better; a cell plus its own votes is used.
    std::vector<std::pair<std::size_t, std::array<int, 3>>> cells;
    for (const auto& [c, v] : grid) cells.push_back({v.size(), c});
    std::stable_sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    // Rotation clustering within the top cells (greedy, seeds in vote order).
    struct Cluster {
      Isometry3d T;
      int votes;
      Eigen::Quaterniond q_seed;
      Eigen::Vector4d q_sum;
      Eigen::Vector3d t_sum;
    };
    std::vector<Cluster> clusters;
    const std::size_t top_cells = std::min<std::size_t>(cells.size(), std::size_t(s.max_hypotheses) * 2);
    for (std::size_t ci = 0; ci < top_cells; ++ci) {
      std::vector<Cluster> local;
      for (const Vote* v : grid[cells[ci].second]) {
        bool merged = false;
        for (auto& c : local) {
          const double ang = Eigen::AngleAxisd(c.T.linear().transpose() * v->T.linear()).angle();
          if (ang < s.rotation_cluster) {
            ++c.votes;
            Eigen::Quaterniond q(v->T.linear());
            if (q.dot(c.q_seed) < 0) q.coeffs() = -q.coeffs();
            c.q_sum += q.coeffs();
            c.t_sum += v->T.translation();
            merged = true;
            break;
          }
        }
        if (!merged) {
          const Eigen::Quaterniond q(v->T.linear());
          local.push_back({v->T, 1, q, q.coeffs(), v->T.translation()});
        }
      }
      for (auto& c : local) {  // cluster mean pose (quaternion average, sign-aligned to the seed)
        Eigen::Quaterniond q;
        q.coeffs() = c.q_sum.normalized();
        c.T.linear() = q.toRotationMatrix();
        c.T.translation() = c.t_sum / double(c.votes);
      }
      clusters.insert(clusters.end(), local.begin(), local.end());
    }
    std::stable_sort(clusters.begin(), clusters.end(), [](const Cluster& a, const Cluster& b) { return a.votes > b.votes; });
    if (clusters.size() > std::size_t(s.max_hypotheses)) clusters.resize(std::size_t(s.max_hypotheses));

    // Verify: score, ICP on the facing model points, re-score.
    std::vector<Detection> dets(clusters.size());
    std::vector<char> ok(clusters.size(), 0);
    parallel_for(
        clusters.size(),
        [&](std::size_t b, std::size_t e) {
          for (std::size_t h = b; h < e; ++h) {
            std::vector<std::size_t> facing;
            const Support s0 = alignment_support(m, clusters[h].T, tree, scene, s.sensor_position, gate * 2.0f, cos_normal, &facing);
            if (s0.supported < s.min_support / 2 || facing.size() < 6) continue;
            registration::IcpSettings is;
            is.cost = registration::IcpCost::point_to_plane;
            is.initial_guess = clusters[h].T;
            is.max_correspondence_distance = 3.0 * vs.voxel_size;
            is.max_iterations = s.icp_iterations;
            is.num_threads = 1;
            const auto icp = registration::icp(select(m.cloud, facing), target, is);
            const Isometry3d T = is_finite(icp.T_target_source) ? orthonormalized(icp.T_target_source) : clusters[h].T;
            const Support s1 = alignment_support(m, T, tree, scene, s.sensor_position, gate, cos_normal, nullptr);
            Detection d;
            d.model = m.name;
            d.model_index = int(mi);
            d.T_scene_model = T;
            d.support = s1.supported;
            d.score = s1.facing > 0 ? double(s1.supported) / double(s1.facing) : 0.0;
            d.votes = clusters[h].votes;
            d.visibility = d.score;
            d.icp_rmse = icp.rmse;
            if (d.score >= s.min_score && d.support >= s.min_support) {
              dets[h] = d;
              ok[h] = 1;
            }
          }
        },
        ParallelSettings{s.parallel.num_threads, 1});
    for (std::size_t h = 0; h < dets.size(); ++h)
      if (ok[h]) candidates.push_back(dets[h]);
  }

  // NMS: best score x support first; drop candidates whose centre is near an accepted one.
  std::stable_sort(candidates.begin(), candidates.end(), [](const Detection& a, const Detection& b) {
    const double qa = a.score * a.support, qb = b.score * b.support;
    return qa != qb ? qa > qb : a.support > b.support;
  });
  for (const auto& c : candidates) {
    const auto& mc = models[std::size_t(c.model_index)];
    const Eigen::Vector3d pc = c.T_scene_model * mc.centroid.cast<double>();
    bool dup = false;
    for (const auto& a : result.detections) {
      const auto& ma = models[std::size_t(a.model_index)];
      const Eigen::Vector3d pa = a.T_scene_model * ma.centroid.cast<double>();
      if ((pc - pa).norm() < s.nms_distance * std::min(mc.diameter, ma.diameter)) {
        dup = true;
        break;
      }
    }
    if (!dup) result.detections.push_back(c);
  }
  // Pick list: most exposed first (visibility, then closer to the sensor).
  result.pick_order.resize(result.detections.size());
  std::iota(result.pick_order.begin(), result.pick_order.end(), 0);
  auto dist = [&](int i) {
    const auto& d = result.detections[std::size_t(i)];
    return (d.T_scene_model * models[std::size_t(d.model_index)].centroid.cast<double>() - s.sensor_position.cast<double>()).norm();
  };
  std::stable_sort(result.pick_order.begin(), result.pick_order.end(), [&](int a, int b) {
    const double va = result.detections[std::size_t(a)].visibility, vb = result.detections[std::size_t(b)].visibility;
    if (std::abs(va - vb) > 0.05) return va > vb;
    return dist(a) < dist(b);
  });
  if (result.detections.empty())
    result.message = result.matches == 0 ? "no detections: no scene triplet matched any model pair"
                                         : "no detections: no hypothesis passed the alignment score";
  else
    result.message = std::to_string(result.detections.size()) + " detections";
  result.seconds = timer.seconds();
  return result;
}

}  // namespace rpk::recognition
