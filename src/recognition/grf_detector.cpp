// GRF matching (thesis seed 003, chapter 3, Fig. 3.6): scene voxel grid, bin structure removal, normals
// toward the sensor, planar patches with boundary edge directions (grf_patches.cpp); every (patch, model
// face, edge-direction pair, in-plane flip) aligns the two global reference frames
// F = [u, n x u, n]: R = F_scene F_model^T, the plane offsets give the translation along the normal and
// the patch's extent along u and n x u (end-aligned or centred) the in-plane translation. The votes are
// clustered (rotated copies of a symmetric part dropped as duplicates), refined by ICP and selected with the
// code shared with the vector-pair and PPF detectors (poses reaching below the bin floor dropped first).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include "internal/scene_preparation.hpp"
#include "internal/bin_structure.hpp"
#include "internal/detection_selection.hpp"
#include "internal/hypothesis_refinement.hpp"
#include "internal/pose_clustering.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/recognition/grf_detector.hpp"
#include "rpk/registration/icp.hpp"
#include "rpk/registration/registration_target.hpp"
#include "rpk/search/kd_tree.hpp"

namespace rpk::recognition {
namespace {

// A global reference frame on a plane: axes u (edge), v = n x u, n, and the extent of a point set along u and v.
struct PlaneFrame {
  Eigen::Matrix3d F;     ///< columns u, v, n
  double lo[2], hi[2];   ///< extent along u, v [unit]
};

PlaneFrame plane_frame(const Vector3f& n, const Vector3f& u_in, const std::vector<Vector3f>& pts, const std::vector<std::uint32_t>* idx) {
  PlaneFrame f;
  const Eigen::Vector3d nd = n.cast<double>().normalized();
  Eigen::Vector3d u = u_in.cast<double>();
  u = (u - nd.dot(u) * nd).normalized();
  f.F.col(0) = u;
  f.F.col(1) = nd.cross(u);
  f.F.col(2) = nd;
  f.lo[0] = f.lo[1] = 1e300;
  f.hi[0] = f.hi[1] = -1e300;
  auto add = [&](const Vector3f& p) {
    const Eigen::Vector3d q = p.cast<double>();
    for (int a = 0; a < 2; ++a) {
      const double x = f.F.col(a).dot(q);
      f.lo[a] = std::min(f.lo[a], x);
      f.hi[a] = std::max(f.hi[a], x);
    }
  };
  if (idx)
    for (auto i : *idx) add(pts[i]);
  else
    for (const auto& p : pts) add(p);
  return f;
}

// Edge directions of a plane, or `count` evenly spaced in-plane directions when it has none.
std::vector<Vector3f> directions_or_fallback(const Vector3f& n, const std::vector<Vector3f>& dirs, int count) {
  if (!dirs.empty()) return dirs;
  std::vector<Vector3f> out;
  const Vector3f a = n.unitOrthogonal(), b = n.cross(a);
  for (int k = 0; k < std::max(1, count); ++k) {
    const double th = std::numbers::pi * double(k) / double(std::max(1, count));
    out.push_back(float(std::cos(th)) * a + float(std::sin(th)) * b);
  }
  return out;
}

// Frame-alignment votes of one model against the scene patches.
std::vector<internal::PoseVote> align_frames(const GrfModel& m, const std::vector<PlanarPatch>& patches, const PointCloud& scene,
                                             const GrfDetectSettings& s, float spacing, std::size_t& pairs) {
  std::vector<std::vector<PlaneFrame>> face_frames;
  for (const auto& f : m.faces) {
    std::vector<PlaneFrame> fr;
    // (A face or patch without edge directions spreads its weight over the fallback angles.)
    for (const auto& u : directions_or_fallback(f.normal, f.edge_directions, s.fallback_directions))
      fr.push_back(plane_frame(f.normal, u, f.vertices, nullptr));
    face_frames.push_back(std::move(fr));
  }
  std::vector<internal::PoseVote> votes;
  const double slack = 2.0 * double(spacing);
  for (const auto& p : patches) {
    std::vector<PlaneFrame> pfr;
    for (const auto& u : directions_or_fallback(p.normal, p.edge_directions, s.fallback_directions))
      pfr.push_back(plane_frame(p.normal, u, scene.positions, &p.indices));
    for (std::size_t fi = 0; fi < m.faces.size(); ++fi) {
      const GrfFace& f = m.faces[fi];
      if (p.area < s.min_patch_area * f.area) continue;
      ++pairs;
      // One pairing's evidence is the share of the face the patch covers, split over its guesses (fallback
      // angles, end-aligned shifts), so a small patch's many nearby guesses do not outvote one sure alignment.
      float coverage = float(std::min(1.0, p.area / f.area));
      if (p.edge_directions.empty()) coverage /= float(pfr.size());
      if (f.edge_directions.empty()) coverage /= float(face_frames[fi].size());
      for (const PlaneFrame& fm : face_frames[fi]) {
        const double mlen[2] = {fm.hi[0] - fm.lo[0], fm.hi[1] - fm.lo[1]};
        for (const PlaneFrame& fs0 : pfr) {
          for (int flip = 0; flip < 2; ++flip) {
            // Flip = rotation by pi about n: u -> -u, v -> -v, extents mirrored.
            PlaneFrame fs = fs0;
            if (flip) {
              fs.F.col(0) = -fs0.F.col(0);
              fs.F.col(1) = -fs0.F.col(1);
              for (int a = 0; a < 2; ++a) {
                fs.lo[a] = -fs0.hi[a];
                fs.hi[a] = -fs0.lo[a];
              }
            }
            std::vector<double> shifts[2];
            bool fits = true;
            for (int a = 0; a < 2; ++a) {
              const double slen = fs.hi[a] - fs.lo[a];
              if (slen > (1.0 + s.extent_tolerance) * mlen[a] + slack) {
                // Longer than the face: not that face, unless coplanar faces of parts lying side by side
                // (touching flanges) merged into one patch (larger than the face too), whose two ends are then the
                // parts' true edges.
                if (slen > s.merged_extent * mlen[a] + slack || p.area < (1.0 + s.extent_tolerance) * f.area) fits = false;
                shifts[a].push_back(fs.lo[a] - fm.lo[a]);
                shifts[a].push_back(fs.hi[a] - fm.hi[a]);
                continue;
              }
              shifts[a].push_back(0.5 * (fs.lo[a] + fs.hi[a]) - 0.5 * (fm.lo[a] + fm.hi[a]));
              if (slen < s.full_extent * mlen[a]) {  // partly occluded: one of its ends is a true edge
                shifts[a].push_back(fs.lo[a] - fm.lo[a]);
                shifts[a].push_back(fs.hi[a] - fm.hi[a]);
              }
            }
            if (!fits) continue;
            const Eigen::Matrix3d R = fs.F * fm.F.transpose();
            const float weight = coverage / float(shifts[0].size() * shifts[1].size());
            const double dn = double(p.offset) - double(f.offset);
            for (double du : shifts[0])
              for (double dv : shifts[1]) {
                Isometry3d T = Isometry3d::Identity();
                T.linear() = R;
                T.translation() = fs.F * Eigen::Vector3d(du, dv, dn);
                if (is_finite(T)) votes.push_back({T, weight});
              }
          }
        }
      }
    }
  }
  return votes;
}

// Clusters by weight (heaviest first) without those that put the model's surface where a heavier kept one
// already does: every probe point under pose B within `tolerance` of the model surface under pose A. A
// rotationally symmetric part (the flange: 6 bolt holes, both faces alike) otherwise fills every hypothesis
// slot with rotated copies of its most visible instances and the others get none. The largest distance,
// not the mean (ADD-S): an L-bracket with its legs swapped lies mostly on the true surface (ADD-S 0.06 D)
// but its longer leg's end sticks out by 15 mm, and it must stay a hypothesis of its own.
std::vector<internal::PoseCluster> without_symmetric_duplicates(const std::vector<internal::PoseCluster>& clusters,
                                                                const PointCloud& model, const Isometry3d& T_centroid_model,
                                                                double tolerance, int max_keep) {
  std::vector<internal::PoseCluster> kept;
  if (model.empty()) return kept;
  const KdTree tree(model.positions);
  std::vector<Eigen::Vector3d> probe;
  const std::size_t stride = std::max<std::size_t>(1, model.size() / 64);
  for (std::size_t i = 0; i < model.size(); i += stride) probe.push_back(model.positions[i].cast<double>());
  std::vector<Isometry3d> kept_inverse;
  for (const auto& c : clusters) {
    const Isometry3d T = c.T_scene_model * T_centroid_model;
    bool duplicate = false;
    for (std::size_t k = 0; k < kept.size() && !duplicate; ++k) {
      // (Coinciding surfaces have nearby centroids; 5 x the tolerance is a loose, cheap first test.)
      if ((kept[k].T_scene_model.translation() - c.T_scene_model.translation()).norm() > 5.0 * tolerance) continue;
      const Isometry3d T_a_b = kept_inverse[k] * T;
      const float tolerance2 = float(tolerance * tolerance);
      Neighbor nb;
      duplicate = true;
      for (std::size_t i = 0; i < probe.size() && duplicate; ++i)
        duplicate = tree.nearest((T_a_b * probe[i]).cast<float>(), nb) && nb.squared_distance <= tolerance2;
    }
    if (duplicate) continue;
    kept.push_back(c);
    kept_inverse.push_back(T.inverse());
    if (int(kept.size()) >= max_keep) break;
  }
  return kept;
}

// Clusters refined per model: hypotheses_per_patch x scene patches, at least max_hypotheses, at most 4 x that.
int hypotheses_for(const GrfDetectSettings& s, std::size_t patches) {
  return int(std::lround(std::clamp(s.hypotheses_per_patch * double(patches), double(s.max_hypotheses), 4.0 * s.max_hypotheses)));
}

// Median distance to the nearest other point over about 500 evenly strided points.
float median_neighbor_distance(const PointCloud& cloud, const KdTree& tree) {
  std::vector<float> d;
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / 500);
  for (std::size_t i = 0; i < cloud.size(); i += stride) {
    const auto k = tree.knn(cloud.positions[i], 2);
    if (k.size() == 2) d.push_back(std::sqrt(k[1].squared_distance));
  }
  if (d.empty()) return 0.0f;
  std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
  return d[d.size() / 2];
}

}  // namespace

DetectResult detect_grf(const PointCloud& scene_in, const std::vector<GrfModel>& models, const GrfDetectSettings& s) {
  Timer timer;
  if (models.empty()) throw InvalidArgument("detect_grf: no models given");
  if (!(s.scene_voxel > 0.0)) throw InvalidArgument("detect_grf: scene_voxel must be > 0 (got " + std::to_string(s.scene_voxel) + ")");
  const PointCloud finite = remove_non_finite(scene_in);
  if (finite.size() < 10)
    throw InvalidArgument("detect_grf: scene has " + std::to_string(finite.size()) + " finite points (need >= 10)");
  double dmin = models[0].diameter, dmax = 0.0;
  for (const auto& m : models) {
    if (m.cloud.empty() || m.faces.empty() || !(m.diameter > 0.0) || !m.cloud.has_normals())
      throw InvalidArgument("detect_grf: model '" + m.name + "' is not trained (no points or no planar faces)");
    dmin = std::min(dmin, m.diameter);
    dmax = std::max(dmax, m.diameter);
  }
  const double scene_size = bounding_box(finite).diagonal();
  for (const auto& m : models) internal::check_scene_units("detect_grf", scene_size, m.name, m.diameter, s.unit_ratio_limit);
  DetectResult result;
  VoxelDownsampleSettings vs;
  vs.voxel_size = float(s.scene_voxel * dmin);
  vs.num_threads = s.parallel.num_threads;
  PointCloud scene;
  scene.positions = voxel_downsample(finite, vs).cloud.positions;
  if (s.remove_dominant_plane) {
    result.plane_points_removed = internal::remove_bin_structure_from(scene, s, vs.voxel_size, dmax, &result.floor);
  }
  internal::estimate_scene_normals(scene, s.normal_neighbors, s.sensor_position, true, s.parallel.num_threads);
  if (scene.size() < 10) {
    result.message = "no detections: scene has too few points near any model (after downsampling and bin structure removal)";
    result.seconds = timer.seconds();
    return result;
  }
  result.scene_points = scene.size();
  const KdTree tree = build_kd_tree(scene);
  PlanarPatchSettings ps = s.patches;
  // Patch growing, boundary and area work in point spacings: the voxel, or the scan's own spacing where it is
  // sparser (a small model, the hex nut, sets a voxel finer than the scan; links of 2 voxels then split faces).
  ps.spacing = std::max(vs.voxel_size, median_neighbor_distance(scene, tree));
  const std::vector<PlanarPatch> patches = extract_planar_patches(scene, tree, ps);
  result.reference_points = patches.size();
  if (patches.empty()) {
    result.message = "no detections: the scene has no planar patch (GRF matching needs plane-like parts; use vector pairs)";
    result.seconds = timer.seconds();
    return result;
  }
  registration::RegistrationTargetSettings rts;
  rts.need_normals = true;
  rts.num_threads = s.parallel.num_threads;
  const registration::RegistrationTarget target(scene, rts);
  const internal::ScoringScene scoring_scene{scene, tree, target};
  internal::RefinementSettings refinement = internal::refinement_settings_from(s, vs.voxel_size);
  refinement.icp.distance_shrink_factor = 0.85;
  refinement.icp.min_correspondence_distance = 3.0 * vs.voxel_size;
  refinement.initial_support_fraction = 0.0;  // end-aligned guesses may be off by the occluded part; ICP decides
  // A frame alignment on a full face is exact, and point-to-plane ICP can slide a plate along its face:
  // keep the aligned pose when it is supported better.
  refinement.keep_initial_if_better = true;

  std::vector<Detection> candidates;
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    const GrfModel& m = models[mi];
    std::size_t pairs = 0;
    std::vector<internal::PoseVote> votes = align_frames(m, patches, scene, s, ps.spacing, pairs);
    result.triplets += pairs;
    result.matches += votes.size();
    // Cluster poses of the model centroid (so rotation differences do not spread translations).
    const Isometry3d to_centroid(Eigen::Translation3d(m.centroid.cast<double>()));
    for (auto& v : votes) v.T_scene_model = v.T_scene_model * to_centroid;
    // A scene of many faces holds many parts: more clusters to refine (GrfDetectSettings::hypotheses_per_patch).
    const int max_hypotheses = hypotheses_for(s, patches.size());
    internal::PoseClusteringSettings cs;
    cs.translation_cell = s.cluster_translation * m.diameter;
    cs.rotation_radius = s.cluster_rotation;
    cs.max_clusters = 4 * max_hypotheses;
    const std::vector<internal::PoseCluster> clusters = without_symmetric_duplicates(
        internal::cluster_poses(votes, cs), m.cloud, to_centroid.inverse(), s.duplicate_distance * m.diameter, max_hypotheses);
    std::vector<internal::Hypothesis> hypotheses;
    for (const auto& c : clusters) hypotheses.push_back({c.T_scene_model * to_centroid.inverse(), c.votes});
    internal::RefinementSettings rs = refinement;
    rs.icp.max_correspondence_distance = std::max(s.icp_start_distance * m.diameter, 3.0 * vs.voxel_size);
    for (auto& d : internal::refine_hypotheses(m.cloud, m.name, int(mi), hypotheses, scoring_scene, rs, s.parallel.num_threads))
      candidates.push_back(std::move(d));
  }
  // A plate's face explains the scene equally well from either side of it: the pose turned over onto the
  // visible face puts the other leg into the floor, which only the floor can rule out.
  internal::SelectionSettings selection = internal::selection_settings(s);
  selection.floor = result.floor;
  selection.floor_penetration = s.floor_penetration;
  internal::select_detections(scene, std::move(candidates), internal::selection_models(models), selection, result);
  internal::set_result_message(result, "no planar patch matched any model face", "no pose hypothesis passed the support score");
  result.seconds = timer.seconds();
  return result;
}

}  // namespace rpk::recognition
