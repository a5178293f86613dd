#pragma once
// Helpers for the cloud I/O tests: a random cloud carrying every attribute, exact comparison, and
// small file writers for hand-made broken inputs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "rpk/core/error.hpp"
#include "rpk/core/point_cloud.hpp"
#include "rpk/core/random.hpp"
#include "rpk/io/point_cloud_io.hpp"

namespace rpk::test {

/// n random points with normals, colours (multiples of 1/255 so uchar storage is exact), intensities,
/// labels, curvatures and one scalar field "confidence".
inline PointCloud full_random_cloud(std::size_t n, std::uint64_t seed = 7) {
  Rng rng(seed);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.positions.emplace_back(float(rng.uniform(-5, 5)), float(rng.uniform(-5, 5)), float(rng.uniform(-5, 5)));
    Vector3f nrm(float(rng.normal()), float(rng.normal()), float(rng.normal()));
    c.normals.push_back(nrm.normalized());
    c.colors.emplace_back(float(rng.uniform_int(0, 255)) / 255.0f, float(rng.uniform_int(0, 255)) / 255.0f,
                          float(rng.uniform_int(0, 255)) / 255.0f);
    c.intensities.push_back(float(rng.uniform(0, 100)));
    c.labels.push_back(int(rng.uniform_int(-1, 40)));
    c.curvatures.push_back(float(rng.uniform(0, 0.33)));
    c.scalar_fields["confidence"].push_back(float(rng.uniform(0, 1)));
  }
  return c;
}

/// Write settings with one encoding.
inline io::WriteCloudSettings with_encoding(io::Encoding e) {
  io::WriteCloudSettings s;
  s.encoding = e;
  return s;
}

/// Writes raw bytes to a file.
inline void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

/// The message of the rpk::Error `f` throws (fails the test if it does not throw).
template <class F>
std::string error_message(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an rpk::Error";
  return {};
}

inline void expect_vec3_eq(const std::vector<Vector3f>& a, const std::vector<Vector3f>& b, float tol, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i)
    ASSERT_LE((a[i] - b[i]).cwiseAbs().maxCoeff(), tol) << what << " differ at " << i;
}

/// Attribute-by-attribute comparison (exact for floats written in binary or shortest text).
inline void expect_clouds_equal(const PointCloud& a, const PointCloud& b, float tol = 0.0f, bool check_scalars = true) {
  expect_vec3_eq(a.positions, b.positions, tol, "positions");
  expect_vec3_eq(a.normals, b.normals, tol, "normals");
  expect_vec3_eq(a.colors, b.colors, 1e-6f, "colors");
  EXPECT_EQ(a.intensities, b.intensities);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.curvatures, b.curvatures);
  if (check_scalars) {
    EXPECT_EQ(a.scalar_fields, b.scalar_fields);
  }
}

}  // namespace rpk::test
