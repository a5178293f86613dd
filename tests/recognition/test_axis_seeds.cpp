// Ground-truth tests of the axis seeds (recognition/internal/axis_seeds.hpp): the candidates of one part
// along one axis give one line, and a stepped shaft placed on the axis of the shaft it carries (its first two
// steps) slides to its true pose, the right way round.
#include <gtest/gtest.h>
#include <cmath>
#include "recognition/internal/axis_seeds.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/registration/registration_target.hpp"
#include "rpk/search/kd_tree.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/parts.hpp"

namespace rpk::recognition::internal {
namespace {

Detection candidate(int model_index, const Isometry3d& T, double score) {
  Detection d;
  d.model_index = model_index;
  d.T_scene_model = T;
  d.score = score;
  return d;
}

Isometry3d pose(const Eigen::AngleAxisd& R, const Eigen::Vector3d& t) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = R.toRotationMatrix();
  T.translation() = t;
  return T;
}

// A stepped shaft's surface points (1.5 mm apart), and the scene they make at pose G.
struct SteppedShaftScene {
  PointCloud model, scene;
  Isometry3d G;
  KdTree tree;
  registration::RegistrationTarget target;
  SupportSettings support;

  explicit SteppedShaftScene(const Isometry3d& pose_of_part)
      : model(stepped_shaft_points()), scene(transformed(model, pose_of_part)), G(pose_of_part), tree(build_kd_tree(scene)),
        target(scene, target_settings()) {
    support.sensor_position = Vector3f(0.0f, 0.0f, 0.5f);
    support.gate = 0.001f;
    support.cos_normal = 0.9f;
    support.ignore_normal_sign = true;
  }
  ScoringScene scoring() const { return {scene, tree, target}; }

  static PointCloud stepped_shaft_points() {
    VoxelDownsampleSettings vs;
    vs.voxel_size = 0.0015f;
    vs.mode = VoxelDownsampleMode::nearest_to_centroid;
    return voxel_downsample(sim::sample_surface(sim::builtin_part("stepped_shaft").mesh, 40000, 3), vs).cloud;
  }
  static PointCloud transformed(const PointCloud& c, const Isometry3d& T) {
    PointCloud out = c;
    for (std::size_t i = 0; i < c.size(); ++i) {
      out.positions[i] = (T * c.positions[i].cast<double>()).cast<float>();
      out.normals[i] = (T.linear() * c.normals[i].cast<double>()).cast<float>();
    }
    return out;
  }
  static registration::RegistrationTargetSettings target_settings() {
    registration::RegistrationTargetSettings rts;
    rts.need_normals = true;
    return rts;
  }
};

TEST(AxisSeeds, OnePartsCandidatesAlongOneAxisGiveOneLine) {
  const SymmetryAxis z{Eigen::Vector3d(0.0, 0.0, 0.02), Eigen::Vector3d::UnitZ()};
  const std::vector<const SymmetryAxis*> axes{&z, nullptr};
  const Isometry3d T = pose(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 0).normalized()), Eigen::Vector3d(0.05, 0.0, 0.2));
  const Eigen::Vector3d along = T.linear() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d aside = T.linear() * Eigen::Vector3d::UnitX();
  auto moved = [&](const Eigen::Vector3d& by) { return Isometry3d(Eigen::Translation3d(by)) * T; };
  const Isometry3d flipped = T * pose(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()), Eigen::Vector3d(0, 0, 0.04));
  const std::vector<Detection> candidates{
      candidate(0, moved(0.015 * along), 0.6),  // a step off along the axis
      candidate(0, T, 0.9),
      candidate(0, flipped, 0.5),              // end for end, its axis point where T's is
      candidate(1, T, 0.95),                   // a model with no axis
      candidate(0, moved(0.01 * aside), 0.4),  // a parallel axis 10 mm aside: another part
  };
  AxisLineSettings s;
  s.max_distance = 0.002;
  s.max_along = 0.02;
  const auto lines = candidate_axis_lines(candidates, axes, s);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_DOUBLE_EQ(lines[0].score, 0.9);  // best first: the line of T itself
  EXPECT_LT((lines[0].point - T * z.point).norm(), 1e-9);
  EXPECT_GT(std::abs(lines[0].direction.dot(along)), 1.0 - 1e-9);
  EXPECT_DOUBLE_EQ(lines[1].score, 0.4);
  s.max_along = 0.01;  // the candidate a step off is now a line of its own
  EXPECT_EQ(candidate_axis_lines(candidates, axes, s).size(), 3u);
}

TEST(AxisSeeds, StepwiseSolidOnItsSubPartsAxisSlidesToItsPose) {
  // The line: the axis of the shaft on the stepped shaft's first two steps, through the shaft's centroid,
  // pointing the other way.
  const SteppedShaftScene x(pose(Eigen::AngleAxisd(1.2, Eigen::Vector3d(0.3, 1, 0.2).normalized()), Eigen::Vector3d(0.02, -0.01, 0.1)));
  const AxisLine line{x.G * Eigen::Vector3d(0, 0, 0.0275), -(x.G.linear() * Eigen::Vector3d::UnitZ()), 1.0};
  const SymmetryAxis axis{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()};
  const auto seeds = axis_seed_hypotheses(x.model, axis, 0.07, {line}, x.scoring(), x.support);
  ASSERT_EQ(seeds.size(), 2u);
  const int s0 = facing_support(x.model, seeds[0].T_scene_model, x.tree, x.scene, x.support).supported;
  const int s1 = facing_support(x.model, seeds[1].T_scene_model, x.tree, x.scene, x.support).supported;
  const Isometry3d& best = s0 >= s1 ? seeds[0].T_scene_model : seeds[1].T_scene_model;
  EXPECT_LT((best.translation() - x.G.translation()).norm(), 0.001);  // the 27.5 mm found to a 1 mm step
  EXPECT_GT((best.linear() * Eigen::Vector3d::UnitZ()).dot(x.G.linear() * Eigen::Vector3d::UnitZ()), 1.0 - 1e-9);
  // End for end it is supported less: its narrow step lies where the wide one is.
  EXPECT_LT(std::min(s0, s1), 0.8 * std::max(s0, s1));
}

}  // namespace
}  // namespace rpk::recognition::internal
