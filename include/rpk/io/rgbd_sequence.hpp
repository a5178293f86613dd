#pragma once
// RGB-D sequences in the TUM RGB-D layout (Sturm et al., "A Benchmark for the Evaluation of RGB-D SLAM
// Systems", IROS 2012): a folder with rgb.txt and depth.txt (`timestamp filename` lines, '#' comments),
// the PNGs they name, and optionally groundtruth.txt (a TUM trajectory). ICL-NUIM (Handa et al., ICRA
// 2014) ships the same layout; its camera has fy = -480 (the renderer's image y axis points up), which
// PinholeCamera::icl_nuim() carries so that back-projected points agree with ICL's ground-truth poses.
//
// Colour and depth are paired like TUM's associate.py: candidate pairs within max_dt, taken greedily by
// increasing time difference, each image used at most once (rpk::associate_by_time).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rpk/core/camera.hpp"
#include "rpk/core/image.hpp"
#include "rpk/core/trajectory.hpp"

namespace rpk::io {

/// Camera presets by name: "fr1", "fr2", "fr3", "icl", "kinect" (525 / 525 / 319.5 / 239.5).
/// Throws InvalidArgument naming the accepted names.
PinholeCamera camera_preset(const std::string& name);

struct RgbdSequenceSettings {
  double max_dt = 0.02;              ///< [s] max |t_rgb - t_depth| for a colour/depth pair (associate.py default)
  double groundtruth_max_dt = 0.02;  ///< [s] max |t_rgb - t_groundtruth| for a frame's ground-truth pose
  /// Camera choice, first that applies: `camera`; `camera_preset` (see camera_preset()); the folder's
  /// calib.json; the folder name (freiburg1 / fr1, freiburg2 / fr2, freiburg3 / fr3, icl); kinect default.
  std::optional<PinholeCamera> camera = std::nullopt;
  std::string camera_preset = {};
  /// Raw depth units per metre. 0 = calib.json's "depth_scale" if present, else 5000 (TUM, ICL-NUIM).
  double depth_scale = 0.0;
  bool load_groundtruth = true;  ///< read groundtruth.txt when the folder has one
};

/// One associated colour/depth pair, before loading.
struct RgbdIndexEntry {
  double rgb_timestamp = 0.0;    ///< [s]
  double depth_timestamp = 0.0;  ///< [s]
  std::filesystem::path rgb_path = {};  ///< absolute or relative to the working directory (folder / file name)
  std::filesystem::path depth_path = {};
  std::optional<Isometry3d> T_world_camera = std::nullopt;  ///< ground truth nearest to rgb_timestamp, if any within groundtruth_max_dt
};

/// A loaded frame: colour, raw 16-bit depth, and the ground-truth pose when known.
struct RgbdFrame {
  double timestamp = 0.0;        ///< [s] colour timestamp
  double depth_timestamp = 0.0;  ///< [s]
  ColorImage color = {};
  DepthImage16 depth = {};  ///< raw units; metres = raw / depth_scale
  std::optional<Isometry3d> T_world_camera = std::nullopt;
};

/// Index entries read from one TUM list file (rgb.txt / depth.txt): `timestamp filename`.
struct TumListEntry {
  double timestamp = 0.0;  ///< [s]
  std::string file = {};   ///< as written, relative to the folder
};
/// Reads a TUM list file, sorted by time. ParseError on a line that is not `timestamp filename`.
std::vector<TumListEntry> read_tum_list(const std::filesystem::path& path);

/// A TUM-layout RGB-D sequence opened from a folder. Holds the index, camera and ground truth;
/// frame(i) loads images on demand, so opening a long sequence is cheap.
class RgbdSequence {
 public:
  RgbdSequence() = default;
  /// Throws IoError / ParseError for a missing folder or index file, a broken index file or calib.json,
  /// and InvalidArgument when no colour/depth pair lies within max_dt.
  static RgbdSequence open(const std::filesystem::path& folder, const RgbdSequenceSettings& settings = {});

  std::size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }
  const RgbdIndexEntry& entry(std::size_t i) const;
  const std::vector<RgbdIndexEntry>& entries() const { return entries_; }
  /// Loads frame i (colour + depth PNG). Throws InvalidArgument for i >= size(), IoError / ParseError
  /// from the image reader, and ParseError when colour and depth sizes differ.
  RgbdFrame frame(std::size_t i) const;

  const PinholeCamera& camera() const { return camera_; }
  /// Where the camera came from: "settings", "preset fr2", "calib.json", "folder name (fr1)", "default".
  const std::string& camera_source() const { return camera_source_; }
  double depth_scale() const { return depth_scale_; }
  const std::filesystem::path& folder() const { return folder_; }
  bool has_groundtruth() const { return !groundtruth_.empty(); }
  const Trajectory& groundtruth() const { return groundtruth_; }
  /// Colour images listed in rgb.txt that found no depth image within max_dt.
  std::size_t unmatched_rgb() const { return unmatched_rgb_; }

 private:
  std::filesystem::path folder_;
  std::vector<RgbdIndexEntry> entries_;
  PinholeCamera camera_;
  std::string camera_source_;
  double depth_scale_ = 5000.0;
  Trajectory groundtruth_;
  std::size_t unmatched_rgb_ = 0;
};

/// One frame for write_tum_index (what a simulator renders).
struct TumIndexFrame {
  double timestamp = 0.0;                 ///< [s] colour timestamp
  std::optional<double> depth_timestamp = std::nullopt;  ///< [s] defaults to timestamp
  std::string rgb_file = {};              ///< relative to the folder, e.g. "rgb/000001.png"
  std::string depth_file = {};            ///< e.g. "depth/000001.png"
  std::optional<Isometry3d> T_world_camera = std::nullopt;  ///< written to groundtruth.txt
};

/// Writes rgb.txt and depth.txt into `folder` (which must exist), and groundtruth.txt when the frames
/// carry poses (all or none: InvalidArgument otherwise). Each file is written atomically. Images are
/// not written here (write them with write_color_png / write_depth_png).
void write_tum_index(const std::filesystem::path& folder, const std::vector<TumIndexFrame>& frames);

}  // namespace rpk::io
