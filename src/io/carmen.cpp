// CARMEN log reader and writer (FLASER, RLASER, ROBOTLASER1, ODOM, PARAM), gzip read through zlib's
// gzopen/gzgets (which also reads plain text transparently) and gzip write through deflate.
#include "rpk/io/carmen.hpp"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <numbers>
#include <sstream>
#include <string_view>

#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"

namespace rpk::io {
namespace {

/// Whitespace tokenizer over one line; numbers parsed with from_chars (locale independent, fast).
class Tokens {
 public:
  explicit Tokens(std::string_view s) {
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
      const std::size_t b = i;
      while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
      if (i > b) tokens_.push_back(s.substr(b, i - b));
    }
  }
  std::size_t size() const { return tokens_.size(); }
  std::size_t remaining() const { return tokens_.size() - pos_; }
  std::string_view word(const char* field) {
    if (pos_ >= tokens_.size()) throw std::string("missing field '") + field + "'";
    return tokens_[pos_++];
  }
  double number(const char* field) {
    const auto t = word(field);
    double v = 0.0;
    const char* b = t.data();
    const char* e = t.data() + t.size();
    if (b != e && *b == '+') ++b;
    auto [p, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || p != e) {
      // CARMEN writes "nan" / "inf" for some readings; from_chars handles those, anything else is bad.
      throw std::string("field '") + field + "' is not a number: '" + std::string(t) + "'";
    }
    return v;
  }
  long integer(const char* field, long lo, long hi) {
    const double v = number(field);
    if (v != std::floor(v) || v < double(lo) || v > double(hi))
      throw std::string("field '") + field + "' must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
          "], got " + std::to_string(v);
    return long(v);
  }
  SE2 pose(const char* what) {
    SE2 p;
    p.x = number(what);
    p.y = number(what);
    p.theta = number(what);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta))
      throw std::string("non-finite ") + what;
    return p;
  }

 private:
  std::vector<std::string_view> tokens_;
  std::size_t pos_ = 0;
};

constexpr long kMaxBeams = 100000;

void read_trailer(Tokens& tok, double& ts, std::string& host, double& logger_ts) {
  ts = tok.number("ipc_timestamp");
  // Some old logs end after the timestamp; host and logger timestamp are optional.
  if (tok.remaining() > 0) host = std::string(tok.word("ipc_hostname"));
  logger_ts = tok.remaining() > 0 ? tok.number("logger_timestamp") : ts;
  if (!std::isfinite(ts)) throw std::string("non-finite ipc_timestamp");
}

void read_ranges(Tokens& tok, std::vector<float>& out, long n, const char* field) {
  out.resize(std::size_t(n));
  for (long i = 0; i < n; ++i) out[std::size_t(i)] = float(tok.number(field));
}

}  // namespace

void carmen_flaser_geometry(std::size_t n, double fov, double& start_angle, double& angular_resolution) {
  start_angle = -0.5 * fov;
  if (n <= 1) {
    angular_resolution = 0.0;
    return;
  }
  angular_resolution = (n % 2 == 0) ? fov / double(n) : fov / double(n - 1);
}

bool parse_carmen_line(const std::string& text, std::size_t line_number, const CarmenReadSettings& settings, CarmenLog& log,
                       std::string& reason) {
  Tokens tok(text);
  if (tok.size() == 0) return true;
  try {
    const std::string_view type = tok.word("message type");
    if (type.front() == '#') return true;
    if (type == "FLASER" || type == "RLASER") {
      CarmenLaserScan s;
      s.kind = type == "FLASER" ? CarmenLaserKind::front : CarmenLaserKind::rear;
      const long n = tok.integer("num_readings", 0, kMaxBeams);
      read_ranges(tok, s.ranges, n, "range_reading");
      s.laser_pose = tok.pose("laser pose x y theta");
      s.robot_pose = tok.pose("odometry pose x y theta");
      read_trailer(tok, s.timestamp, s.host, s.logger_timestamp);
      if (tok.remaining() != 0) throw std::string("unexpected ") + std::to_string(tok.remaining()) + " extra fields";
      s.fov = settings.flaser_fov;
      carmen_flaser_geometry(s.ranges.size(), s.fov, s.start_angle, s.angular_resolution);
      s.line = line_number;
      if ((s.kind == CarmenLaserKind::front && settings.read_front_laser) ||
          (s.kind == CarmenLaserKind::rear && settings.read_rear_laser))
        log.scans.push_back(std::move(s));
    } else if (type == "ROBOTLASER1") {
      CarmenLaserScan s;
      s.kind = CarmenLaserKind::robot_laser;
      s.laser_type = int(tok.integer("laser_type", -1000000, 1000000));
      s.start_angle = tok.number("start_angle");
      s.fov = tok.number("field_of_view");
      s.angular_resolution = tok.number("angular_resolution");
      s.max_range = tok.number("maximum_range");
      s.accuracy = tok.number("accuracy");
      s.remission_mode = int(tok.integer("remission_mode", -1000000, 1000000));
      const long n = tok.integer("num_readings", 0, kMaxBeams);
      read_ranges(tok, s.ranges, n, "range_reading");
      const long m = tok.integer("num_remissions", 0, kMaxBeams);
      read_ranges(tok, s.remissions, m, "remission");
      s.laser_pose = tok.pose("laser pose x y theta");
      s.robot_pose = tok.pose("robot pose x y theta");
      s.laser_tv = tok.number("laser_tv");
      s.laser_rv = tok.number("laser_rv");
      s.forward_safety_dist = tok.number("forward_safety_dist");
      s.side_safety_dist = tok.number("side_safety_dist");
      s.turn_axis = tok.number("turn_axis");
      read_trailer(tok, s.timestamp, s.host, s.logger_timestamp);
      if (tok.remaining() != 0) throw std::string("unexpected ") + std::to_string(tok.remaining()) + " extra fields";
      s.line = line_number;
      if (settings.read_robot_laser) log.scans.push_back(std::move(s));
    } else if (type == "ODOM") {
      CarmenOdometry o;
      o.pose = tok.pose("odometry pose x y theta");
      o.tv = tok.number("tv");
      o.rv = tok.number("rv");
      o.accel = tok.number("accel");
      read_trailer(tok, o.timestamp, o.host, o.logger_timestamp);
      if (tok.remaining() != 0) throw std::string("unexpected ") + std::to_string(tok.remaining()) + " extra fields";
      o.line = line_number;
      log.odometry.push_back(std::move(o));
    } else if (type == "PARAM") {
      const std::string name(tok.word("parameter name"));
      const std::string value(tok.word("parameter value"));
      log.params[name] = value;
    } else {
      bool plausible = !type.empty();
      for (char c : type) plausible = plausible && (std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_');
      if (!plausible) throw std::string("unknown message type '") + std::string(type) + "'";
      ++log.ignored_messages;
    }
  } catch (const std::string& what) {
    reason = what;
    return false;
  }
  return true;
}

CarmenLog read_carmen_log(const std::filesystem::path& path, const CarmenReadSettings& settings) {
  require_readable_file(path);
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr) throw IoError(path, "cannot open for reading");
  gzbuffer(f, 1 << 17);
  CarmenLog log;
  std::string line;
  std::vector<char> buf(1 << 16);
  std::size_t line_number = 0;
  std::string reason;
  auto handle = [&](const std::string& text) {
    ++line_number;
    if (!parse_carmen_line(text, line_number, settings, log, reason)) {
      if (settings.on_error == OnError::stop) {
        gzclose(f);
        throw ParseError(path, line_number, reason);
      }
      log.skipped.push_back({line_number, reason});
    }
  };
  bool pending = false;
  while (true) {
    char* r = gzgets(f, buf.data(), int(buf.size()));
    if (r == nullptr) break;
    const std::size_t len = std::strlen(buf.data());
    if (len > 0 && buf[len - 1] == '\n') {
      line.append(buf.data(), len - 1);
      handle(line);
      line.clear();
      pending = false;
    } else {
      line.append(buf.data(), len);  // a line longer than the buffer: keep reading
      pending = true;
    }
  }
  int errnum = 0;
  const char* msg = gzerror(f, &errnum);
  if (errnum != Z_OK && errnum != Z_STREAM_END) {
    const std::string what = msg ? msg : "read error";
    gzclose(f);
    throw IoError(path, "read failed after line " + std::to_string(line_number) + " (" + what + "; truncated gzip?)");
  }
  gzclose(f);
  if (pending && !line.empty()) handle(line);
  log.lines = line_number;
  return log;
}

namespace {

void put(std::string& s, double v) {
  char b[64];
  auto [p, ec] = std::to_chars(b, b + sizeof(b), v);
  (void)ec;
  s.append(b, p);
  s.push_back(' ');
}
void put_pose(std::string& s, const SE2& p) {
  put(s, p.x);
  put(s, p.y);
  put(s, p.theta);
}
void put_trailer(std::string& s, double ts, const std::string& host, double logger_ts) {
  put(s, ts);
  s += host.empty() ? std::string("nohost") : host;
  s.push_back(' ');
  put(s, logger_ts);
  s.back() = '\n';
}

void append_scan(std::string& s, const CarmenLaserScan& scan, bool as_robot_laser) {
  if (scan.kind == CarmenLaserKind::robot_laser || as_robot_laser) {
    s += "ROBOTLASER1 ";
    put(s, scan.laser_type);
    put(s, scan.start_angle);
    put(s, scan.fov);
    put(s, scan.angular_resolution);
    put(s, scan.max_range);
    put(s, scan.accuracy);
    put(s, scan.remission_mode);
    put(s, double(scan.ranges.size()));
    for (float r : scan.ranges) put(s, double(r));
    put(s, double(scan.remissions.size()));
    for (float r : scan.remissions) put(s, double(r));
    put_pose(s, scan.laser_pose);
    put_pose(s, scan.robot_pose);
    put(s, scan.laser_tv);
    put(s, scan.laser_rv);
    put(s, scan.forward_safety_dist);
    put(s, scan.side_safety_dist);
    put(s, scan.turn_axis);
  } else {
    s += scan.kind == CarmenLaserKind::front ? "FLASER " : "RLASER ";
    put(s, double(scan.ranges.size()));
    for (float r : scan.ranges) put(s, double(r));
    put_pose(s, scan.laser_pose);
    put_pose(s, scan.robot_pose);
  }
  put_trailer(s, scan.timestamp, scan.host, scan.logger_timestamp);
}

void append_odometry(std::string& s, const CarmenOdometry& o) {
  s += "ODOM ";
  put_pose(s, o.pose);
  put(s, o.tv);
  put(s, o.rv);
  put(s, o.accel);
  put_trailer(s, o.timestamp, o.host, o.logger_timestamp);
}

std::string gzip_compress(const std::string& data, const std::filesystem::path& path) {
  z_stream zs{};
  if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw IoError(path, "cannot initialise gzip compression");
  std::string out;
  out.resize(deflateBound(&zs, uLong(data.size())) + 64);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = uInt(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = uInt(out.size());
  const int rc = deflate(&zs, Z_FINISH);
  const std::size_t written = zs.total_out;
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw IoError(path, "gzip compression failed");
  out.resize(written);
  return out;
}

}  // namespace

void write_carmen_log(const std::filesystem::path& path, const CarmenLog& log, const CarmenWriteSettings& settings) {
  std::string s;
  s += "# CARMEN log written by rpk\n";
  s += "# ODOM x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp\n";
  s += "# FLASER num_readings [range_readings] x y theta odom_x odom_y odom_theta ipc_timestamp ipc_hostname logger_timestamp\n";
  for (const auto& [name, value] : log.params) s += "PARAM " + name + " " + value + " nohost 0\n";
  std::size_t i = 0, j = 0;
  while (i < log.scans.size() || j < log.odometry.size()) {
    bool take_odom;
    if (i >= log.scans.size()) take_odom = true;
    else if (j >= log.odometry.size()) take_odom = false;
    else take_odom = settings.interleave_by_time ? log.odometry[j].timestamp <= log.scans[i].timestamp : true;
    if (take_odom) append_odometry(s, log.odometry[j++]);
    else append_scan(s, log.scans[i++], settings.scans_as_robot_laser);
  }
  const std::string ext = path.extension().string();
  const bool gz = ext == ".gz" || ext == ".GZ";
  const std::string bytes = gz ? gzip_compress(s, path) : s;
  AtomicFile file(path);
  file.stream().write(bytes.data(), std::streamsize(bytes.size()));
  file.commit();
}

}  // namespace rpk::io
