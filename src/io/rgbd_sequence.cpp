// TUM RGB-D / ICL-NUIM sequence folders (layout and camera rules in rpk/io/rgbd_sequence.hpp; calib.json
// fields in docs/io.md).
#include "rpk/io/rgbd_sequence.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "io/internal/text_lines.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/io/image_io.hpp"
#include "rpk/io/trajectory_io.hpp"

namespace rpk::io {

using internal::format_double;

PinholeCamera camera_preset(const std::string& name) {
  if (name == "fr1" || name == "freiburg1") return PinholeCamera::tum_fr1();
  if (name == "fr2" || name == "freiburg2") return PinholeCamera::tum_fr2();
  if (name == "fr3" || name == "freiburg3") return PinholeCamera::tum_fr3();
  if (name == "icl" || name == "icl_nuim") return PinholeCamera::icl_nuim();
  if (name == "kinect" || name == "default") return PinholeCamera::kinect_default();
  throw InvalidArgument("unknown camera preset '" + name + "'; expected fr1, fr2, fr3, icl or kinect");
}

std::vector<TumListEntry> read_tum_list(const std::filesystem::path& path) {
  auto in = internal::open_text_file(path);
  std::vector<TumListEntry> entries;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const auto fields = internal::split_fields(line);
    if (internal::is_blank_or_comment(fields)) continue;
    if (fields.size() != 2)
      throw ParseError(path, line_number, "expected 2 columns (timestamp filename), got " + std::to_string(fields.size()));
    entries.push_back({internal::parse_double(fields[0], path, line_number, "timestamp"), std::string(fields[1])});
  }
  if (in.bad()) throw IoError(path, "read error");
  std::stable_sort(entries.begin(), entries.end(), [](const TumListEntry& a, const TumListEntry& b) { return a.timestamp < b.timestamp; });
  return entries;
}

namespace {

struct CalibFile {
  PinholeCamera camera;
  std::optional<double> depth_scale;
};

double json_number(const nlohmann::json& j, const char* field, const std::filesystem::path& path) {
  if (!j.contains(field)) throw ParseError(path, 0, std::string("missing field '") + field + "'");
  const auto& v = j.at(field);
  if (!v.is_number()) throw ParseError(path, 0, std::string("field '") + field + "': expected a number");
  return v.get<double>();
}

CalibFile read_calib_json(const std::filesystem::path& path) {
  auto in = internal::open_text_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(path, 0, std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) throw ParseError(path, 0, "expected a JSON object with width, height, fx, fy, cx, cy");
  CalibFile calib;
  PinholeCamera& cam = calib.camera;
  cam.width = int(json_number(j, "width", path));
  cam.height = int(json_number(j, "height", path));
  if (j.contains("intrinsic_matrix")) {
    // Open3D's PinholeCameraIntrinsic JSON: 3x3 K stored column-major.
    const auto& K = j.at("intrinsic_matrix");
    if (!K.is_array() || K.size() != 9 || !std::all_of(K.begin(), K.end(), [](const auto& x) { return x.is_number(); }))
      throw ParseError(path, 0, "field 'intrinsic_matrix': expected 9 numbers (3x3, column-major)");
    cam.fx = K[0].get<double>();
    cam.fy = K[4].get<double>();
    cam.cx = K[6].get<double>();
    cam.cy = K[7].get<double>();
  } else {
    cam.fx = json_number(j, "fx", path);
    cam.fy = json_number(j, "fy", path);
    cam.cx = json_number(j, "cx", path);
    cam.cy = json_number(j, "cy", path);
  }
  for (const auto& [name, field] : {std::pair{"k1", &cam.k1}, {"k2", &cam.k2}, {"p1", &cam.p1}, {"p2", &cam.p2}, {"k3", &cam.k3}})
    if (j.contains(name)) *field = json_number(j, name, path);
  if (j.contains("depth_scale")) {
    calib.depth_scale = json_number(j, "depth_scale", path);
    if (!(*calib.depth_scale > 0)) throw ParseError(path, 0, "field 'depth_scale': expected a positive number (raw units per metre)");
  }
  try {
    cam.validate();
  } catch (const InvalidArgument& e) {
    throw ParseError(path, 0, std::string("camera is not valid: ") + e.what());
  }
  return calib;
}

/// Preset name guessed from a folder name such as rgbd_dataset_freiburg1_xyz or living_room_traj0_frei_png.
std::optional<std::string> guess_preset_from_name(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  for (const char* icl : {"icl", "living_room", "livingroom", "office_room", "_frei_png"})
    if (name.find(icl) != std::string::npos) return "icl";
  for (const auto& [pattern, preset] : {std::pair{"freiburg1", "fr1"}, {"freiburg2", "fr2"}, {"freiburg3", "fr3"},
                                        {"fr1", "fr1"}, {"fr2", "fr2"}, {"fr3", "fr3"}})
    if (name.find(pattern) != std::string::npos) return std::string(preset);
  return std::nullopt;
}

Trajectory stamps_as_trajectory(const std::vector<TumListEntry>& list) {
  Trajectory t(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) t[i].timestamp = list[i].timestamp;
  return t;
}

}  // namespace

RgbdSequence RgbdSequence::open(const std::filesystem::path& folder, const RgbdSequenceSettings& settings) {
  if (!std::filesystem::exists(folder)) throw IoError(folder, "sequence folder does not exist");
  if (!std::filesystem::is_directory(folder)) throw IoError(folder, "expected a folder in TUM RGB-D layout (rgb.txt, depth.txt), got a file");
  if (!(settings.max_dt >= 0) || !(settings.groundtruth_max_dt >= 0))
    throw InvalidArgument("RgbdSequenceSettings: max_dt and groundtruth_max_dt must be >= 0");
  if (settings.depth_scale < 0 || !std::isfinite(settings.depth_scale))
    throw InvalidArgument("RgbdSequenceSettings: depth_scale must be > 0 (raw units per metre) or 0 for the default");

  RgbdSequence seq;
  seq.folder_ = folder;

  // Camera and depth scale.
  std::optional<CalibFile> calib;
  const auto calib_path = folder / "calib.json";
  if (std::filesystem::exists(calib_path)) calib = read_calib_json(calib_path);
  if (settings.camera) {
    settings.camera->validate();
    seq.camera_ = *settings.camera;
    seq.camera_source_ = "settings";
  } else if (!settings.camera_preset.empty()) {
    seq.camera_ = camera_preset(settings.camera_preset);
    seq.camera_source_ = "preset " + settings.camera_preset;
  } else if (calib) {
    seq.camera_ = calib->camera;
    seq.camera_source_ = "calib.json";
  } else {
    // weakly_canonical drops a trailing '/' so "data/rgbd_dataset_freiburg1_xyz/" still names the folder.
    const auto name = std::filesystem::weakly_canonical(std::filesystem::absolute(folder)).filename().string();
    if (const auto preset = guess_preset_from_name(name)) {
      seq.camera_ = camera_preset(*preset);
      seq.camera_source_ = "folder name (" + *preset + ")";
    } else {
      seq.camera_ = PinholeCamera::kinect_default();
      seq.camera_source_ = "default";
    }
  }
  seq.depth_scale_ = settings.depth_scale > 0 ? settings.depth_scale : (calib && calib->depth_scale ? *calib->depth_scale : 5000.0);

  // Index files and association.
  const auto rgb = read_tum_list(folder / "rgb.txt");
  const auto depth = read_tum_list(folder / "depth.txt");
  const auto pairs = associate_by_time(stamps_as_trajectory(rgb), stamps_as_trajectory(depth), settings.max_dt);
  if (pairs.empty())
    throw InvalidArgument(folder.string() + ": no colour/depth pair within max_dt = " + format_double(settings.max_dt) + " s (" +
                          std::to_string(rgb.size()) + " colour, " + std::to_string(depth.size()) + " depth images listed)");
  seq.unmatched_rgb_ = rgb.size() - pairs.size();

  const auto gt_path = folder / "groundtruth.txt";
  if (settings.load_groundtruth && std::filesystem::exists(gt_path)) seq.groundtruth_ = read_tum_trajectory(gt_path);

  seq.entries_.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    RgbdIndexEntry e;
    e.rgb_timestamp = rgb[i].timestamp;
    e.depth_timestamp = depth[j].timestamp;
    e.rgb_path = folder / rgb[i].file;
    e.depth_path = folder / depth[j].file;
    if (const auto k = closest_pose_index(seq.groundtruth_, e.rgb_timestamp, settings.groundtruth_max_dt))
      e.T_world_camera = seq.groundtruth_[*k].pose;
    seq.entries_.push_back(std::move(e));
  }
  return seq;
}

const RgbdIndexEntry& RgbdSequence::entry(std::size_t i) const {
  if (i >= entries_.size())
    throw InvalidArgument("RgbdSequence: frame index " + std::to_string(i) + " out of range (size " + std::to_string(entries_.size()) + ")");
  return entries_[i];
}

RgbdFrame RgbdSequence::frame(std::size_t i) const {
  const auto& e = entry(i);
  RgbdFrame f;
  f.timestamp = e.rgb_timestamp;
  f.depth_timestamp = e.depth_timestamp;
  f.color = read_color_png(e.rgb_path);
  f.depth = read_depth_png(e.depth_path);
  f.T_world_camera = e.T_world_camera;
  if (f.color.width != f.depth.width || f.color.height != f.depth.height)
    throw ParseError(e.depth_path, 0,
                     "depth image is " + std::to_string(f.depth.width) + "x" + std::to_string(f.depth.height) +
                         " but its colour image " + e.rgb_path.string() + " is " + std::to_string(f.color.width) + "x" +
                         std::to_string(f.color.height) + "; expected registered images of one size");
  return f;
}

void write_tum_index(const std::filesystem::path& folder, const std::vector<TumIndexFrame>& frames) {
  if (!std::filesystem::is_directory(folder)) throw IoError(folder, "expected an existing folder for rgb.txt / depth.txt");
  const bool with_poses = !frames.empty() && frames.front().T_world_camera.has_value();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    const auto where = "write_tum_index: frame " + std::to_string(i) + ": ";
    if (f.T_world_camera.has_value() != with_poses) throw InvalidArgument(where + "either all frames carry T_world_camera or none");
    if (!std::isfinite(f.timestamp) || (f.depth_timestamp && !std::isfinite(*f.depth_timestamp)))
      throw InvalidArgument(where + "timestamp is not finite");
    for (const auto* file : {&f.rgb_file, &f.depth_file})
      if (file->empty() || internal::split_fields(*file).size() != 1 || file->front() == '#')
        throw InvalidArgument(where + "file name '" + *file + "' must be non-empty, without whitespace, not starting with '#'");
  }
  write_file_atomically(folder / "rgb.txt", [&](std::ostream& out) {
    out << "# color images\n# timestamp filename\n";
    for (const auto& f : frames) out << format_double(f.timestamp) << ' ' << f.rgb_file << '\n';
  });
  write_file_atomically(folder / "depth.txt", [&](std::ostream& out) {
    out << "# depth maps\n# timestamp filename\n";
    for (const auto& f : frames) out << format_double(f.depth_timestamp.value_or(f.timestamp)) << ' ' << f.depth_file << '\n';
  });
  if (with_poses) {
    Trajectory gt;
    gt.reserve(frames.size());
    for (const auto& f : frames) gt.push_back({f.timestamp, *f.T_world_camera});
    write_tum_trajectory(folder / "groundtruth.txt", gt);
  }
}

}  // namespace rpk::io
