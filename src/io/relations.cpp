// Freiburg relation files (Kuemmerle et al. 2009): `t1 t2 x y z roll pitch yaw` per line.
#include "rpk/io/relations.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <string_view>

#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"

namespace rpk::io {

Isometry3d Relation::transform() const {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

Relation Relation::from_transform(double t1, double t2, const Isometry3d& T) {
  Relation r;
  r.t1 = t1;
  r.t2 = t2;
  r.x = T.translation().x();
  r.y = T.translation().y();
  r.z = T.translation().z();
  const Eigen::Matrix3d R = T.linear();
  r.pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  r.roll = std::atan2(R(2, 1), R(2, 2));
  r.yaw = std::atan2(R(1, 0), R(0, 0));
  return r;
}

std::vector<Relation> read_relations(const std::filesystem::path& path) {
  require_readable_file(path);
  std::ifstream in(path);
  if (!in) throw IoError(path, "cannot open for reading");
  static const char* kFields[8] = {"t1", "t2", "x", "y", "z", "roll", "pitch", "yaw"};
  std::vector<Relation> out;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::string_view s(line);
    double v[8];
    int count = 0;
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == ',')) ++i;
      if (i >= s.size()) break;
      if (s[i] == '#') {
        break;
      }
      const std::size_t b = i;
      while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r' && s[i] != ',') ++i;
      if (count >= 8) throw ParseError(path, n, "expected 8 fields 't1 t2 x y z roll pitch yaw', found more");
      const char* first = s.data() + b;
      if (*first == '+') ++first;
      auto [p, ec] = std::from_chars(first, s.data() + i, v[count]);
      if (ec != std::errc() || p != s.data() + i || !std::isfinite(v[count]))
        throw ParseError(path, n, std::string("field '") + kFields[count] + "' is not a finite number: '" +
                                      std::string(s.substr(b, i - b)) + "'");
      ++count;
    }
    if (count == 0) continue;  // blank line or comment
    if (count != 8)
      throw ParseError(path, n, "expected 8 fields 't1 t2 x y z roll pitch yaw', found " + std::to_string(count));
    Relation r;
    r.t1 = v[0];
    r.t2 = v[1];
    r.x = v[2];
    r.y = v[3];
    r.z = v[4];
    r.roll = v[5];
    r.pitch = v[6];
    r.yaw = v[7];
    r.line = n;
    out.push_back(r);
  }
  if (in.bad()) throw IoError(path, "read error after line " + std::to_string(n));
  return out;
}

void write_relations(const std::filesystem::path& path, const std::vector<Relation>& relations) {
  write_file_atomically(path, [&](std::ostream& os) {
    char buf[64];
    for (const auto& r : relations) {
      const double v[8] = {r.t1, r.t2, r.x, r.y, r.z, r.roll, r.pitch, r.yaw};
      for (int k = 0; k < 8; ++k) {
        auto [p, ec] = std::to_chars(buf, buf + sizeof(buf), v[k]);
        (void)ec;
        os.write(buf, p - buf);
        os.put(k == 7 ? '\n' : ' ');
      }
    }
  });
}

}  // namespace rpk::io
