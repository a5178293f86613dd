// Ground-truth tests of the rotational symmetry used by vector-pair voting: the catalogue's solids of
// revolution (shaft, stepped shaft, washer) and the hex bolt (its head's corners move 1.4 mm, within 3 % of
// its diameter) have their axis found, the parts with a discrete symmetry or none (hex nut, flange with
// bolt holes, L-bracket, pipe elbow) have none; every pose of a symmetric family
// has one canonical pose, and it is a member of the family.
#include <gtest/gtest.h>
#include <cmath>
#include "recognition/internal/rotation_symmetry.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/parts.hpp"

namespace rpk::recognition::internal {
namespace {

// Surface points on a grid of 0.02 x the diameter, as a trained model cloud.
PointCloud model_cloud(const TriangleMesh& mesh) {
  const PointCloud dense = sim::sample_surface(mesh, 40000, 3);
  VoxelDownsampleSettings vs;
  vs.voxel_size = float(0.02 * bounding_box(dense).diagonal());
  vs.mode = VoxelDownsampleMode::nearest_to_centroid;
  return voxel_downsample(dense, vs).cloud;
}

TEST(RotationSymmetry, SolidsOfRevolutionHaveTheirAxis) {
  for (const auto& part : sim::builtin_parts()) {
    const PointCloud cloud = model_cloud(part.mesh);
    const float tolerance = float(0.03 * bounding_box(cloud).diagonal());
    const auto axis = rotation_symmetry_axis(cloud, tolerance);
    const bool revolution = part.name == "shaft" || part.name == "stepped_shaft" || part.name == "washer" || part.name == "hex_bolt";
    EXPECT_EQ(axis.has_value(), revolution) << part.name;
    if (axis) {  // the catalogue builds them about z through x = y = 0
      EXPECT_GT(std::abs(axis->direction.z()), 0.999) << part.name;
      EXPECT_LT(axis->point.head<2>().norm(), 1e-3) << part.name;
    }
  }
}

TEST(RotationSymmetry, OneCanonicalPosePerFamily) {
  const SymmetryAxis line{Eigen::Vector3d(0.01, -0.02, 0.0), Eigen::Vector3d(0.0, 0.6, 0.8)};
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, -0.5).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.1, 0.05, 0.3);
  const Eigen::Vector3d reference(0.0, 0.0, 1.0);
  auto turned = [&](double phi) {
    Isometry3d turn = Isometry3d::Identity();
    turn.linear() = Eigen::AngleAxisd(phi, line.direction).toRotationMatrix();
    turn.translation() = line.point - turn.linear() * line.point;
    return T * turn;
  };
  const Isometry3d canonical = canonical_symmetric_pose(T, line, reference);
  for (double phi : {0.3, 1.7, -2.9, 3.1}) {
    const Isometry3d c = canonical_symmetric_pose(turned(phi), line, reference);
    EXPECT_LT((c.matrix() - canonical.matrix()).norm(), 1e-9) << phi;
  }
  // A member of the family: the axis line lands where T puts it, and T^-1 * canonical turns about it.
  const Isometry3d delta = T.inverse() * canonical;
  EXPECT_LT((delta * line.point - line.point).norm(), 1e-9);
  EXPECT_LT((delta.linear() * line.direction - line.direction).norm(), 1e-9);
  // The fixed model direction off the axis points along the reference projected off the scene axis.
  const Eigen::Vector3d A = T.linear() * line.direction;
  const Eigen::Vector3d want = (reference - reference.dot(A) * A).normalized();
  Eigen::Vector3d b = Eigen::Vector3d::UnitX();
  b = (b - b.dot(line.direction) * line.direction).normalized();
  EXPECT_GT((canonical.linear() * b).dot(want), 1.0 - 1e-9);
}

}  // namespace
}  // namespace rpk::recognition::internal
