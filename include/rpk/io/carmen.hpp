#pragma once
// CARMEN log files (the text format of the CARMEN robot navigation toolkit, used by the Radish and the
// Freiburg SLAM benchmark logs): FLASER / RLASER (front / rear laser with odometry pose), ROBOTLASER1
// (laser with explicit geometry, laser pose and robot pose), ODOM (odometry) and PARAM lines. Other
// messages (NEFF, SYNC, TRUEPOS, ...) are counted and ignored. `.gz` files are read directly (zlib).
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "rpk/core/transforms.hpp"

namespace rpk::io {

/// What a reader does with a malformed line.
enum class OnError {
  stop,  ///< throw ParseError naming the file and the line
  skip,  ///< drop the line, count it and list it in the result
};

/// Which CARMEN message a laser scan came from.
enum class CarmenLaserKind { front, rear, robot_laser };

struct CarmenLaserScan {
  CarmenLaserKind kind = CarmenLaserKind::front;
  int laser_type = 0;                ///< ROBOTLASER1 laser type id (0 for FLASER / RLASER)
  double start_angle = 0.0;          ///< bearing of the first beam in the laser frame [rad]
  double angular_resolution = 0.0;   ///< bearing step between beams [rad]
  double fov = 0.0;                  ///< field of view [rad]
  double max_range = 0.0;            ///< [m]; 0 = not given by the message (FLASER / RLASER)
  double accuracy = 0.0;             ///< [m] ROBOTLASER1 accuracy field
  int remission_mode = 0;            ///< ROBOTLASER1 remission mode
  std::vector<float> ranges;         ///< [m], one per beam
  std::vector<float> remissions;     ///< ROBOTLASER1 remissions (may be empty)
  SE2 laser_pose;                    ///< laser pose in the odometry frame
  SE2 robot_pose;                    ///< robot (odometry) pose when the scan was taken
  double laser_tv = 0.0, laser_rv = 0.0;                                ///< ROBOTLASER1 [m/s], [rad/s]
  double forward_safety_dist = 0.0, side_safety_dist = 0.0, turn_axis = 0.0;  ///< ROBOTLASER1 [m]
  double timestamp = 0.0;            ///< ipc_timestamp [s]
  std::string host = "nohost";       ///< ipc_hostname
  double logger_timestamp = 0.0;     ///< [s]
  std::size_t line = 0;              ///< 1-based line number in the file (0 when not read from a file)

  /// Bearing of beam i [rad].
  double bearing(std::size_t i) const { return start_angle + double(i) * angular_resolution; }
};

struct CarmenOdometry {
  SE2 pose;                       ///< odometry pose
  double tv = 0.0;                ///< translational velocity [m/s]
  double rv = 0.0;                ///< rotational velocity [rad/s]
  double accel = 0.0;             ///< [m/s^2]
  double timestamp = 0.0;         ///< ipc_timestamp [s]
  std::string host = "nohost";
  double logger_timestamp = 0.0;  ///< [s]
  std::size_t line = 0;
};

struct CarmenSkippedLine {
  std::size_t line = 0;   ///< 1-based
  std::string reason;     ///< what was wrong
};

/// Everything read from one CARMEN log, in file order per message type.
struct CarmenLog {
  std::vector<CarmenLaserScan> scans;           ///< FLASER, RLASER and ROBOTLASER1 in file order
  std::vector<CarmenOdometry> odometry;         ///< ODOM messages
  std::map<std::string, std::string> params;    ///< PARAM name -> value
  std::vector<CarmenSkippedLine> skipped;       ///< malformed lines dropped under OnError::skip
  std::size_t ignored_messages = 0;             ///< well-formed lines of other message types (NEFF, SYNC, ...)
  std::size_t lines = 0;                        ///< lines read
};

struct CarmenReadSettings {
  OnError on_error = OnError::stop;
  bool read_front_laser = true;   ///< keep FLASER
  bool read_rear_laser = true;    ///< keep RLASER
  bool read_robot_laser = true;   ///< keep ROBOTLASER1
  double flaser_fov = 3.14159265358979323846;  ///< FOV assumed for FLASER / RLASER [rad] (180 deg in the public logs)
};

/// Beam geometry of an old-style FLASER / RLASER line with n readings over `fov`, starting at -fov/2:
/// n even -> step fov / n (CARMEN's -90..+89 deg for 180 beams), n odd -> step fov / (n - 1).
void carmen_flaser_geometry(std::size_t n, double fov, double& start_angle, double& angular_resolution);

/// Read a CARMEN log (plain text or gzip). Throws IoError when the file is missing or unreadable,
/// ParseError (file + line) on a malformed line under OnError::stop.
CarmenLog read_carmen_log(const std::filesystem::path& path, const CarmenReadSettings& settings = {});

/// Parse one line (no newline) into `log`. Returns false with `reason` set when malformed.
bool parse_carmen_line(const std::string& text, std::size_t line_number, const CarmenReadSettings& settings, CarmenLog& log,
                       std::string& reason);

struct CarmenWriteSettings {
  bool scans_as_robot_laser = false;  ///< write every scan as ROBOTLASER1 (keeps max range / geometry)
  bool interleave_by_time = true;     ///< merge scans and odometry by timestamp (else odometry first)
};

/// Write a log (atomically). A path ending in ".gz" is gzip-compressed. Front / rear scans are written
/// as FLASER / RLASER unless scans_as_robot_laser; ROBOTLASER1 scans stay ROBOTLASER1.
void write_carmen_log(const std::filesystem::path& path, const CarmenLog& log, const CarmenWriteSettings& settings = {});

}  // namespace rpk::io
