#include <gtest/gtest.h>

#include "rpk/core/error.hpp"
#include "rpk/core/point_cloud.hpp"
#include "testing/scenes.hpp"

using namespace rpk;

TEST(PointCloud, AttributesAreSizeChecked) {
  PointCloud c = test::sphere_cloud(100);
  EXPECT_TRUE(c.has_normals());
  EXPECT_FALSE(c.has_colors());
  c.colors.resize(10);
  EXPECT_FALSE(c.has_colors());
  EXPECT_THROW(c.check_consistent(), InvalidArgument);
  c.colors.resize(100);
  EXPECT_NO_THROW(c.check_consistent());
  EXPECT_THROW(c.scalar_field("missing"), InvalidArgument);
}

TEST(PointCloud, TransformMovesPositionsAndRotatesNormals) {
  PointCloud c = test::sphere_cloud(50);
  const Isometry3d T = test::random_transform(1.0, 2.0, 9);
  PointCloud m = transformed(c, T);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_LT((m.positions[i].cast<double>() - T * c.positions[i].cast<double>()).norm(), 1e-5);
    EXPECT_LT((m.normals[i].cast<double>() - T.linear() * c.normals[i].cast<double>()).norm(), 1e-5);
  }
}

TEST(PointCloud, SelectConcatenateAndBounds) {
  PointCloud c = test::plane_cloud(20);
  c.labels.assign(20, 3);
  c.scalar_fields["class"].assign(20, 1.5f);
  PointCloud s = select(c, {0, 5, 7});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_TRUE(s.has_labels());
  EXPECT_TRUE(s.has_scalar_field("class"));
  EXPECT_EQ(s.positions[1], c.positions[5]);
  EXPECT_THROW(select(c, {20}), InvalidArgument);

  PointCloud both = concatenate(c, s);
  EXPECT_EQ(both.size(), 23u);
  EXPECT_TRUE(both.has_normals());
  EXPECT_TRUE(both.has_scalar_field("class"));
  PointCloud no_labels = s;
  no_labels.labels.clear();
  EXPECT_FALSE(concatenate(c, no_labels).has_labels());

  const AxisAlignedBox box = bounding_box(c);
  EXPECT_FALSE(box.empty());
  EXPECT_LE(box.max.x(), 1.0f);
  EXPECT_GE(box.min.x(), -1.0f);
  EXPECT_TRUE(bounding_box(PointCloud{}).empty());
}

TEST(PointCloud, NonFinitePointsAreFoundAndRemoved) {
  PointCloud c = test::random_cloud(10);
  c.positions[3].x() = std::numeric_limits<float>::quiet_NaN();
  c.positions[6].z() = std::numeric_limits<float>::infinity();
  EXPECT_EQ(finite_indices(c).size(), 8u);
  EXPECT_EQ(remove_non_finite(c).size(), 8u);
  EXPECT_LE(bounding_box(c).max.z(), 1.0f);
}
