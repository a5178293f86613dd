#pragma once
// Hypothesis verification for recognition in bins (thesis seed 003, chapter 5): from candidate
// detections (model, pose) of any detector, choose the subset that best explains the scene. Terms:
// scene consistency from the rendered depth of each hypothesis against the scene depth seen from the
// sensor (model surface in front of the measured surface = conflict; on it = explained pixels), and
// physical collision between chosen hypotheses (outer bounding sphere for a quick reject, inner spheres
// approximating the solid). The two are balanced by the weight w; the subset is optimized greedily and
// then by simulated annealing with a fixed seed. With the bin floor known, a hypothesis reaching below it
// (a leg of a flipped bracket pushed into the floor, hidden behind the part's own visible face) is
// physically impossible and rejected before the subset search, as is a thin part (a washer) whose outline the
// measured face continues: one lying in a face where no such part is.
#include <cstdint>
#include <limits>
#include <vector>
#include "rpk/core/point_cloud.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"

namespace rpk::recognition {

struct HypothesisVerificationSettings {
  Vector3f sensor_position = Vector3f::Zero();  ///< [scene unit] sensor centre of the scene
  double depth_tolerance = 0.0;   ///< [scene unit] |model depth - scene depth| to explain a pixel; 0 = 2 pixel footprints
  double pixel_size = 0.0;        ///< [scene unit] range-image pixel at the median scene depth; 0 = from the point spacing
  double weight = 0.3;            ///< w: collision term weight vs (1 - w) scene consistency (thesis: 0.3)
  double conflict_weight = 1.0;   ///< cost of one model pixel in front of the scene surface, in explained pixels
  /// Cost of one model pixel where the scene has no measurement, in explained pixels. Surface claimed where
  /// nothing was measured (a projector's shadow, a dropout) is evidence of nothing, but of two hypotheses that
  /// explain the same pixels the one claiming less unseen surface is the likelier: on 2 mm pixels a stepped
  /// shaft lying on a shaft, its third step in the shadow beyond the shaft's end, explained 1 % more pixels
  /// than the shaft itself and was chosen (2 small bins of the whole catalogue in 100).
  double unmeasured_weight = 0.2;
  double min_explained_fraction = 0.2;  ///< a chosen hypothesis must explain this share of its visible pixels alone
  /// A hypothesis with more of its visible pixels in conflict (in front of the measured surface) is not chosen.
  /// A true pose has few: in 20 medium bins of the whole catalogue at most 0.23 of them (a thin nut), the median
  /// 0.03-0.15 by part. A washer on a pipe elbow's end or an L-bracket's edge had 0.3-0.5, and explained enough
  /// pixels no other part did to be chosen all the same: 30 of 53 wrong detections in 50 bins were washers.
  double max_conflict_fraction = 0.25;
  /// Outline test (HypothesisVerificationResult::outline_pixels) for hypotheses of thin parts: one whose
  /// visible faces' outline is flush with the scene beyond it in more than this share of its outline samples
  /// (at least min_outline_pixels of them) is not chosen. A 2.5 mm washer lying on a flange's or a bracket's face
  /// where no washer is explains the face's pixels and hides nothing behind it the depth test could see; only
  /// its outline, which the face continues, tells it from a washer lying on that face, whose outline drops
  /// 2.5 mm to it. Medium bins of the whole catalogue, seeds 1-70: 0 of 109 true washers above 0.5, 16 of the
  /// wrong washers verification chose.
  double max_flush_outline_share = 0.5;
  int min_outline_pixels = 10;
  /// [depth tolerances] tested only for models at most this thick (smallest extent along their principal
  /// axes): a thinner part sunk into a face hides its sides less deep than flush_hidden_pixels counts. Medium
  /// bins (tolerance 2.4 mm): the washer alone; small bins (4.8 mm): the thin nut (6.5 mm) too.
  double outline_max_thickness = 2.0;
  double outline_flush_step = 0.5;  ///< [depth tolerances] off the face's continuation within this: flush
  int outline_gap = 2;              ///< [pixels] beyond the silhouette where the scene is sampled
  double outline_min_facing = 0.5;  ///< cosine between a face's normal and the sensor ray for its outline to count
  /// [model point spacings] disk of each point, and [pixels] of the closing, when the outline is drawn
  double outline_splat_radius = 1.0;
  int outline_closing = 2;
  /// Inner spheres may interpenetrate by this fraction of their radius. With splat gaps filled a flange's true
  /// pose beats one turned over 10 mm lower, and its inner spheres then reach 0.1 into those of the flange
  /// leaning on it (medium seed 16; at 0.1 vector pairs alone on medium flanges and hex nuts fell to 0.935).
  double collision_tolerance = 0.3;
  /// A collision between hypotheses of different models costs this many times more. Two parts in one place
  /// cannot both be there: at w = 0.3 the plain cost (w / 2 of both parts' visible pixels against 1 - w per
  /// explained pixel) kept a hex nut sunk into a flange's face beside the flange; x 5 outweighs any pixels
  /// the second part explains. Overlapping poses of one model stay decided by their shared pixels (the
  /// factor on those lost flanges to wrong poses straddling two true ones).
  double cross_model_collision_factor = 5.0;
  /// Each rendered model point covers a disk of this many times its model's point spacing (median distance
  /// to the nearest other point). One pixel per point leaves holes wherever a model is sparser than the
  /// range image (GRF's 2.5 mm flange cloud on 1.2 mm pixels covers a third of its face), so a part's rendered
  /// area, and the pixels it can share with a duplicate, grew with its model's density. 0.5 fills a grid's
  /// holes but for the diagonals and spills least over the silhouette (30-part bins: 0.4 / 0.5 / 0.6 / 0.75
  /// gave 76 / 67 / 73 / 75 wrong detections; with 0, duplicates of one part went through verification).
  double splat_radius = 0.5;
  /// [model point spacings] a hidden pixel whose scene surface lies this close to the candidate's own model
  /// is hidden by the part itself, not by a surface flush with its face (flush_hidden_pixels). Through the
  /// gaps between the splats of a pipe elbow's outer wall and past its grazing sides, its inner wall showed
  /// hidden behind the outer wall: 0.44 of a true pipe's explained pixels, and every pipe went unreported in
  /// medium bins of the whole catalogue. A box sunk flush into the floor keeps most of its sides flush-hidden:
  /// only the pixels next to its top edge lie that close to it.
  double own_surface_gate = 1.5;
  /// Close one-pixel gaps between splats: a pixel left empty between two rendered ones on opposite sides whose
  /// depths agree takes their mean depth. The splats of a model sampled at about the pixel size leave gaps, more
  /// the sparser it is, so a sparse model explained fewer pixels than a dense one of the same surface: the
  /// shaft (1.2 mm points) explained more of a stepped shaft (1.5 mm) than the stepped shaft's own model did,
  /// and 63 of 75 stepped shafts in medium bins of the whole catalogue were lost to shafts.
  bool fill_splat_gaps = true;
  int inner_spheres = 48;         ///< spheres approximating each model's solid
  int annealing_iterations = 2000;  ///< simulated-annealing toggles after the greedy start (0 = greedy only)
  double initial_temperature = 0.05;  ///< as a fraction of the mean visible pixels per hypothesis
  std::uint64_t seed = 1;
  /// Bin floor as (n, d): n . p + d = 0, unit n toward the side the parts rest on; NaN = unknown (no test)
  Eigen::Vector4f floor = Eigen::Vector4f::Constant(std::numeric_limits<float>::quiet_NaN());
  double floor_penetration = 0.1;  ///< [fraction of the model diameter] deeper below the floor: rejected
  /// Points of the bin structure (floor, walls, rims) left out of the scene, or null. They set the depth a
  /// hypothesis is tested against (a part floating in front of the floor conflicts with it) but no part
  /// explains them: a bracket with its legs swapped, reaching onto the floor beside the true part, gained
  /// floor pixels no part can give. The range image spans them too.
  const PointCloud* background = nullptr;
};

struct HypothesisVerificationResult {
  std::vector<int> accepted;           ///< indices into the candidates, in candidate order
  std::vector<int> explained_pixels;   ///< per candidate: scene pixels it explains alone
  std::vector<int> conflict_pixels;    ///< per candidate: model pixels in front of the scene surface
  std::vector<int> visible_pixels;     ///< per candidate: model pixels not hidden behind the scene
  std::vector<int> unmeasured_pixels;  ///< per candidate: model pixels where the scene has no measurement
  /// per candidate: share of its model points on the measured scene surface (facing the sensor, at their
  /// own pixel, within the depth tolerance): an estimate of the part's visibility as the simulator defines it
  std::vector<double> visibility;
  /// per candidate: model pixels hidden (more than twice the depth tolerance) behind a scene surface flush
  /// with an explained pixel of the candidate within 3 pixels. A part's hidden side lies behind something
  /// that continues its own visible face only when the face is not the part's: a hex nut matched onto the
  /// face around a flange's bolt hole, its sides inside the flange.
  /// Not counted: pixels where the surface in front lies on the candidate's own model (within
  /// HypothesisVerificationSettings::own_surface_gate): a hollow part's inner wall behind its outer wall.
  std::vector<int> flush_hidden_pixels;
  /// per candidate of a thin model (outline_max_thickness; 0 for the others): outline samples with evidence.
  /// At each explained pixel on a face toward the sensor, in each image direction where the hypothesis is not
  /// drawn, the scene outline_gap pixels beyond lies behind the measured face's continuation or on it (flush);
  /// in front of it (occluded) or on the model's own surface it is not counted.
  std::vector<int> outline_pixels;
  std::vector<int> flush_outline_pixels;  ///< of those, the flush ones: the face continues past the part's edge
  std::vector<double> floor_depth;     ///< per candidate: [scene unit] deepest model point below the floor (0: none)
  int below_floor = 0;                 ///< candidates rejected for reaching below the floor
  int collisions = 0;                  ///< colliding candidate pairs found
  std::vector<std::pair<int, int>> colliding;  ///< those pairs (i < j), candidate indices
  double cost = 0.0;                   ///< of the accepted subset (lower is better)
  double seconds = 0.0;
};

/// [unit of the plane] how deep the model's deepest point lies below the plane (n . p + d < 0 side) under
/// T_scene_model; 0 when every point is on or above it, or when the plane is not finite.
double depth_below_plane(const PointCloud& model, const Isometry3d& T_scene_model, const Eigen::Vector4f& plane);

/// `model_clouds[d.model_index]` holds each candidate's model points with outward normals (model frame).
/// Throws InvalidArgument on an empty scene, a model index out of range or a model cloud without normals.
HypothesisVerificationResult verify_hypotheses(const PointCloud& scene, const std::vector<Detection>& candidates,
                                               const std::vector<PointCloud>& model_clouds,
                                               const HypothesisVerificationSettings& settings = {});

}  // namespace rpk::recognition
