// Freiburg relation files: parse, round trip, errors with line numbers, the public files.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "rpk/core/error.hpp"
#include "rpk/io/relations.hpp"
#include "testing/shared_data.hpp"

using namespace rpk;
using namespace rpk::io;

TEST(Relations, ParsesRoundTripsAndBuildsTransforms) {
  const auto dir = test::scratch_dir("relations");
  std::ofstream(dir / "r.relations") << "# comment\n976052905.167303 976052911.885496 -0.056990 -0.128430 0 0 0 -1.682210\n\n"
                                        "1 2 1 0 0 0 0 1.5707963267948966\n";
  const auto rels = read_relations(dir / "r.relations");
  ASSERT_EQ(rels.size(), 2u);
  EXPECT_DOUBLE_EQ(rels[0].t1, 976052905.167303);
  EXPECT_DOUBLE_EQ(rels[0].yaw, -1.682210);
  EXPECT_EQ(rels[0].line, 2u);
  const auto T = rels[1].transform();
  const Eigen::Vector3d p = T * Eigen::Vector3d(1, 0, 0);  // rotate 90 deg then shift x by 1
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 1.0, 1e-12);
  const auto back = Relation::from_transform(1, 2, T);
  EXPECT_NEAR(back.yaw, rels[1].yaw, 1e-12);
  write_relations(dir / "w.relations", rels);
  const auto again = read_relations(dir / "w.relations");
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(again[0].t1, rels[0].t1);  // shortest round-trip form keeps every digit
  EXPECT_EQ(again[0].x, rels[0].x);
  EXPECT_EQ(again[1].yaw, rels[1].yaw);
}

TEST(Relations, BadLinesNameTheLine) {
  const auto dir = test::scratch_dir("relations_bad");
  std::ofstream(dir / "a") << "1 2 0 0 0 0 0 0\n1 2 0 0 0 0 0\n";
  try {
    read_relations(dir / "a");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_NE(std::string(e.what()).find("found 7"), std::string::npos);
  }
  std::ofstream(dir / "b") << "1 2 0 0 0 nan 0 0\n";
  EXPECT_THROW(read_relations(dir / "b"), ParseError);
  std::ofstream(dir / "c") << "1 2 0 0 0 0 0 0 9\n";
  EXPECT_THROW(read_relations(dir / "c"), ParseError);
  EXPECT_THROW(read_relations(dir / "missing"), IoError);
}

TEST(Relations, ReadsThePublicIntelFile) {
  RPK_REQUIRE_SHARED_DATA(path, "freiburg_slam_benchmark_2d/intel.relations");
  const auto rels = read_relations(path);
  EXPECT_EQ(rels.size(), 2984u);
  for (const auto& r : rels) {
    EXPECT_EQ(r.z, 0.0);
    EXPECT_LE(std::abs(r.yaw), M_PI + 1e-6);
  }
}
