// The `.rpkm` trained-model file: magic "RPKM", a format version, then a little-endian binary payload
// (parameters, model cloud with normals and observability, selected vector pairs) and an end marker.
#include <fstream>
#include <sstream>
#include "internal/model_file_io.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/recognition/vector_pair_model.hpp"

namespace rpk::recognition {
namespace {

constexpr std::uint32_t kEndMarker = 0x454e444dU;  // "MDNE"

const internal::ModelFileHeader kHeader{"RPKM", VectorPairModel::kVersion, "vector-pair model", "rpk recognize train"};

using internal::put;
using internal::put_vec;

}  // namespace

void write_vector_pair_model(const std::filesystem::path& path, const VectorPairModel& m) {
  io::write_file_atomically(path, [&](std::ostream& os) {
    internal::put_header(os, kHeader, m.name);
    for (double v : {m.diameter, m.l1, m.l2, m.theta, m.angle_step, m.shell_tolerance, m.theta_tolerance}) put(os, v);
    put_vec(os, m.centroid);
    put(os, std::uint64_t(m.enumerated_pairs));
    put(os, std::uint64_t(m.cloud.size()));
    for (std::size_t i = 0; i < m.cloud.size(); ++i) {
      put_vec(os, m.cloud.positions[i]);
      put_vec(os, m.cloud.normals[i]);
      put(os, i < m.point_observability.size() ? m.point_observability[i] : 1.0f);
    }
    put(os, std::uint64_t(m.pairs.size()));
    for (const auto& p : m.pairs) {
      for (int k = 0; k < 3; ++k) put_vec(os, p.points[std::size_t(k)]);
      for (int k = 0; k < 3; ++k) put_vec(os, p.normals[std::size_t(k)]);
      put(os, p.key);
      put(os, p.observability);
      put(os, p.occurrence);
      put(os, p.score);
    }
    put(os, kEndMarker);
  });
}

VectorPairModel read_vector_pair_model(const std::filesystem::path& path) {
  internal::ModelFileReader r(internal::read_model_file_bytes(path), path);
  VectorPairModel m;
  m.name = r.header(kHeader);
  double* fields[] = {&m.diameter, &m.l1, &m.l2, &m.theta, &m.angle_step, &m.shell_tolerance, &m.theta_tolerance};
  for (double* d : fields) *d = r.get<double>("parameters");
  if (!(m.diameter > 0 && m.l1 > 0 && m.l2 > 0 && m.angle_step > 0.01 && m.theta > 0))
    throw ParseError(path, 0, "corrupt model file: parameters (diameter, l1, l2, theta, angle_step) out of range");
  m.centroid = r.vec("centroid");
  m.enumerated_pairs = r.get<std::uint64_t>("enumerated_pairs");
  const auto n = r.count("points", 28);
  m.cloud.positions.resize(n);
  m.cloud.normals.resize(n);
  m.point_observability.resize(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    m.cloud.positions[i] = r.vec("points");
    m.cloud.normals[i] = r.vec("normals");
    m.point_observability[i] = r.get<float>("observability");
  }
  const auto np = r.count("pairs", 88);
  m.pairs.resize(np);
  for (auto& p : m.pairs) {
    for (auto& x : p.points) x = r.vec("pair points");
    for (auto& x : p.normals) x = r.vec("pair normals");
    p.key = r.get<std::uint32_t>("pair key");
    p.observability = r.get<float>("pair observability");
    p.occurrence = r.get<float>("pair occurrence");
    p.score = r.get<float>("pair score");
  }
  if (r.get<std::uint32_t>("end marker") != kEndMarker || r.pos() != r.size())
    throw ParseError(path, 0, "corrupt model file: bad end marker or trailing bytes");
  return m;
}

namespace internal {

std::string read_model_file_bytes(const std::filesystem::path& path) {
  io::require_readable_file(path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path, "cannot open model file");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace internal

}  // namespace rpk::recognition
