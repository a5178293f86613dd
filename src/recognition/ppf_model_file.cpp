// The `.rpkp` trained PPF model file (Drost et al. 2010 model: tau_d-sampled oriented points and the hash
// table of quantized point pair features): magic "RPKP", a format version, then a little-endian payload
// (name, parameters, quantization, centroid, points with normals, dense hash table offsets and entries)
// and an end marker. Read back, a model gives the same detections as the one that was written.
#include <cmath>
#include "internal/model_file_io.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/recognition/ppf_detector.hpp"

namespace rpk::recognition {
namespace {

constexpr std::uint32_t kEndMarker = 0x504e444dU;  // "MDNP"

const internal::ModelFileHeader kHeader{"RPKP", PpfModel::kVersion, "PPF model", "rpk recognize train --method ppf"};

using internal::put;
using internal::put_vec;

}  // namespace

void write_ppf_model(const std::filesystem::path& path, const PpfModel& m) {
  io::write_file_atomically(path, [&](std::ostream& os) {
    internal::put_header(os, kHeader, m.name);
    put(os, m.diameter);
    put(os, m.distance_fraction);
    put(os, std::int32_t(m.angle_bins));
    put(os, m.quantization.distance_step);
    put(os, m.quantization.angle_step);
    put(os, std::int32_t(m.quantization.distance_bins));
    put(os, std::int32_t(m.quantization.angle_bins_half));
    put_vec(os, m.centroid);
    put(os, std::uint64_t(m.cloud.size()));
    for (std::size_t i = 0; i < m.cloud.size(); ++i) {
      put_vec(os, m.cloud.positions[i]);
      put_vec(os, m.cloud.normals[i]);
    }
    put(os, std::uint64_t(m.offsets.size()));
    for (std::uint32_t o : m.offsets) put(os, o);
    put(os, std::uint64_t(m.entries.size()));
    for (const PpfEntry& e : m.entries) {
      put(os, e.point);
      put(os, e.alpha);
    }
    put(os, kEndMarker);
  });
}

PpfModel read_ppf_model(const std::filesystem::path& path) {
  internal::ModelFileReader r(internal::read_model_file_bytes(path), path);
  PpfModel m;
  m.name = r.header(kHeader);
  m.diameter = r.get<double>("diameter");
  m.distance_fraction = r.get<double>("distance_fraction");
  m.angle_bins = r.get<std::int32_t>("angle_bins");
  m.quantization.distance_step = r.get<float>("distance_step");
  m.quantization.angle_step = r.get<float>("angle_step");
  m.quantization.distance_bins = r.get<std::int32_t>("distance_bins");
  m.quantization.angle_bins_half = r.get<std::int32_t>("angle_bins_half");
  if (!(m.diameter > 0.0) || !(m.distance_fraction > 0.0) || m.angle_bins < 1 || !(m.quantization.distance_step > 0.0f) ||
      !(m.quantization.angle_step > 0.0f) || m.quantization.distance_bins < 1 || m.quantization.angle_bins_half < 1 ||
      double(m.quantization.distance_bins) * std::pow(double(m.quantization.angle_bins_half), 3.0) > 4.0e9)
    throw ParseError(path, 0, "corrupt PPF model file: parameters (diameter, tau_d, angle bins, quantization) out of range");
  m.centroid = r.vec("centroid");
  const auto n = r.count("points", 24);
  m.cloud.positions.resize(n);
  m.cloud.normals.resize(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    m.cloud.positions[i] = r.vec("points");
    m.cloud.normals[i] = r.vec("normals");
  }
  const auto no = r.count("hash offsets", 4);
  if (no != std::uint64_t(m.quantization.key_count()) + 1)
    throw ParseError(path, 0, "corrupt PPF model file: " + std::to_string(no) + " hash offsets for " +
                                  std::to_string(m.quantization.key_count()) + " keys (keys + 1 expected)");
  m.offsets.resize(no);
  for (auto& o : m.offsets) o = r.get<std::uint32_t>("hash offsets");
  const auto ne = r.count("hash entries", 8);
  m.entries.resize(ne);
  for (auto& e : m.entries) {
    e.point = r.get<std::uint32_t>("hash entry point");
    e.alpha = r.get<float>("hash entry alpha");
    if (e.point >= n) throw ParseError(path, 0, "corrupt PPF model file: hash entry names point " + std::to_string(e.point) +
                                                    " of " + std::to_string(n));
  }
  for (std::size_t k = 0; k + 1 < m.offsets.size(); ++k)
    if (m.offsets[k] > m.offsets[k + 1]) throw ParseError(path, 0, "corrupt PPF model file: hash offsets decrease at key " + std::to_string(k));
  if (m.offsets.front() != 0 || m.offsets.back() != ne)
    throw ParseError(path, 0, "corrupt PPF model file: hash offsets do not cover the " + std::to_string(ne) + " entries");
  if (r.get<std::uint32_t>("end marker") != kEndMarker || r.pos() != r.size())
    throw ParseError(path, 0, "corrupt PPF model file: bad end marker or trailing bytes");
  return m;
}

}  // namespace rpk::recognition
