// The `room` scene: furniture from boxes, spheres and cylinders with albedo, checker textures and
// temperatures; a looping camera path; people walking back and forth; TUM-layout output.
#include "rpk/sim/room_scene.hpp"

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/io/image_io.hpp"
#include "rpk/io/rgbd_sequence.hpp"
#include "rpk/sim/primitives.hpp"

namespace rpk::sim {
namespace {

Isometry3d at(double x, double y, double z, double yaw = 0.0) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

SceneObject thing(const std::string& name, const Isometry3d& T, const Eigen::Vector3f& albedo, double kelvin = 293.15,
                  double checker = 0.0) {
  SceneObject o;
  o.name = name;
  o.T_scene_model = T;
  o.albedo = albedo;
  o.temperature = kelvin;
  o.checker_size = checker;
  return o;
}

Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Isometry3d T = Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

struct PersonPath {
  Eigen::Vector2d a, b;
};

PersonPath person_path(const RoomSettings& s, int k) {
  Rng rng(s.seed * 7919u + std::uint64_t(k));
  // Walk inside the camera's ellipse (minus the body radius), so the camera never enters a person.
  const double angle = rng.uniform(0, M_PI);
  const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
  const double reach = std::min(s.path_radii.x(), s.path_radii.y()) - 0.35;
  const Eigen::Vector2d c(rng.uniform(-0.2, 0.2) * reach, rng.uniform(-0.2, 0.2) * reach);
  const double len = 0.75 * reach;
  return {c - len * dir, c + len * dir};
}

constexpr int kPersonInstanceBase = 1000;

}  // namespace

RoomSettings room_preset(const std::string& name) {
  RoomSettings s;
  if (name == "small") {
    s.frame_count = 20;
    s.rgbd.intrinsics = PinholeCamera{.width = 320, .height = 240, .fx = 262.5, .fy = 262.5, .cx = 159.5, .cy = 119.5};
    s.thermal.intrinsics = PinholeCamera{.width = 80, .height = 60, .fx = 73.5, .fy = 73.5, .cx = 39.5, .cy = 29.5};
  } else if (name == "medium") {
    s.frame_count = 300;
  } else if (name == "large") {
    s.frame_count = 1000;
    s.people = 2;
  } else {
    throw InvalidArgument("unknown room preset '" + name + "' (known: small, medium, large)");
  }
  return s;
}

Isometry3d room_camera_pose(const RoomSettings& s, double u) {
  const double a = 2 * M_PI * u;
  const Eigen::Vector3d eye(s.path_radii.x() * std::cos(a), s.path_radii.y() * std::sin(a), s.camera_height + 0.1 * std::sin(2 * a));
  // Gaze towards a point that wanders around the centre, so views differ along the loop.
  const Eigen::Vector3d target(0.6 * std::cos(a + 0.8), 0.5 * std::sin(a + 0.8), 0.8 + 0.15 * std::cos(3 * a));
  return look_at(eye, target);
}

RaycastScene make_room_scene(const RoomSettings& s) {
  const double X = s.room_size.x(), Y = s.room_size.y(), Z = s.room_size.z(), t = 0.1;
  RaycastScene scene;
  scene.add(make_box({X + 2 * t, Y + 2 * t, t}), thing("floor", at(0, 0, -0.5 * t), {0.6f, 0.5f, 0.4f}, 292.0, 0.5));
  scene.add(make_box({X + 2 * t, Y + 2 * t, t}), thing("ceiling", at(0, 0, Z + 0.5 * t), {0.9f, 0.9f, 0.9f}, 294.0));
  scene.add(make_box({t, Y, Z}), thing("wall", at(0.5 * (X + t), 0, 0.5 * Z), {0.8f, 0.75f, 0.7f}));
  scene.add(make_box({t, Y, Z}), thing("wall", at(-0.5 * (X + t), 0, 0.5 * Z), {0.7f, 0.8f, 0.75f}));
  scene.add(make_box({X, t, Z}), thing("wall", at(0, 0.5 * (Y + t), 0.5 * Z), {0.75f, 0.7f, 0.8f}));
  scene.add(make_box({X, t, Z}), thing("wall", at(0, -0.5 * (Y + t), 0.5 * Z), {0.8f, 0.8f, 0.65f}));
  // Tables near the walls: a top and four legs.
  auto table = [&](double x, double y, double yaw, const Eigen::Vector3f& colour) {
    const Isometry3d T = at(x, y, 0, yaw);
    scene.add(make_box({1.4, 0.8, 0.05}), thing("table", T * at(0, 0, 0.725), colour));
    for (int i = 0; i < 4; ++i)
      scene.add(make_box({0.05, 0.05, 0.7}), thing("table", T * at((i & 1) ? 0.62 : -0.62, (i & 2) ? 0.32 : -0.32, 0.35), colour));
  };
  table(0.5 * X - 0.6, 0.8, M_PI / 2, {0.55f, 0.35f, 0.2f});
  table(-0.8, -0.5 * Y + 0.5, 0, {0.4f, 0.4f, 0.45f});
  // Objects: boxes (one textured), a ball, a bin, a poster, a warm monitor and a radiator.
  scene.add(make_box({0.4, 0.3, 0.25}), thing("box", at(0.5 * X - 0.6, 0.6, 0.875, 0.3), {0.8f, 0.2f, 0.2f}, 293.15, 0.08));
  scene.add(make_box({0.5, 0.5, 0.5}), thing("box", at(-0.5 * X + 0.5, 0.5 * Y - 0.6, 0.25, 0.5), {0.2f, 0.5f, 0.8f}));
  scene.add(make_box({0.35, 0.35, 0.35}), thing("box", at(-0.5 * X + 0.5, 0.5 * Y - 0.6, 0.675, 0.9), {0.9f, 0.8f, 0.2f}, 293.15, 0.07));
  scene.add(make_sphere(0.15), thing("ball", at(-1.0, -0.5 * Y + 0.5, 0.9), {0.1f, 0.7f, 0.2f}, 293.15, 0.1));
  scene.add(make_cylinder(0.18, 0.5), thing("bin", at(0.5 * X - 0.4, -0.5 * Y + 0.4, 0.25), {0.3f, 0.3f, 0.3f}));
  scene.add(make_box({0.02, 1.0, 0.7}), thing("poster", at(-0.5 * X + 0.01, -0.4, 1.5), {0.9f, 0.3f, 0.6f}, 293.15, 0.12));
  scene.add(make_box({0.05, 0.5, 0.3}), thing("monitor", at(0.5 * X - 0.7, 1.0, 0.95), {0.1f, 0.1f, 0.12f}, 310.0));
  scene.add(make_box({1.0, 0.08, 0.6}), thing("radiator", at(0.6, 0.5 * Y - 0.05, 0.45), {0.95f, 0.95f, 0.95f}, 318.0));
  // People: capsule body and spherical head, warm.
  for (int k = 0; k < s.people; ++k) {
    SceneObject body = thing("person", Isometry3d::Identity(), {0.3f, 0.3f, 0.6f}, 305.0);
    body.instance_id = kPersonInstanceBase + k;
    body.dynamic = true;
    scene.add(make_capsule(0.2, 0.9, 6, 20), body);
    SceneObject head = thing("person", Isometry3d::Identity(), {0.85f, 0.65f, 0.5f}, 308.5);
    head.instance_id = kPersonInstanceBase + k;
    head.dynamic = true;
    scene.add(make_sphere(0.12, 10, 20), head);
  }
  pose_room_people(scene, s, 0.0);
  return scene;
}

void pose_room_people(RaycastScene& scene, const RoomSettings& s, double t) {
  int k = 0;
  for (std::size_t i = 0; i < scene.object_count(); ++i) {
    const SceneObject& o = scene.object(int(i));
    if (!o.dynamic) continue;
    const int person = o.instance_id - kPersonInstanceBase;
    const PersonPath p = person_path(s, person);
    const double len = (p.b - p.a).norm();
    const double phase = std::fmod(s.person_speed * t + 0.37 * len * person, 2 * len);  // back and forth
    const double d = phase < len ? phase : 2 * len - phase;
    const Eigen::Vector2d dir = (p.b - p.a) / len;
    const Eigen::Vector2d xy = p.a + d * dir;
    const double yaw = std::atan2(dir.y(), dir.x()) + (phase < len ? 0 : M_PI);
    const bool is_head = (k++ % 2) == 1;
    const double bob = 0.02 * std::sin(2 * M_PI * 1.8 * t);  // gait
    scene.set_pose(int(i), at(xy.x(), xy.y(), is_head ? 1.60 + bob : 0.65 + bob, yaw));
  }
}

namespace {
nlohmann::json camera_json(const PinholeCamera& c) {
  return {{"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy},
          {"k1", c.k1},       {"k2", c.k2},         {"p1", c.p1}, {"p2", c.p2}, {"k3", c.k3}};
}
nlohmann::json matrix_rows(const Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T.matrix()(r, 0), T.matrix()(r, 1), T.matrix()(r, 2), T.matrix()(r, 3)});
  return rows;
}
void write_list(const std::filesystem::path& path, const std::string& what, const std::vector<std::pair<double, std::string>>& rows) {
  io::write_file_atomically(path, [&](std::ostream& os) {
    os << "# " << what << "\n# timestamp filename\n";
    char buf[64];
    for (const auto& [t, f] : rows) {
      std::snprintf(buf, sizeof buf, "%.6f", t);
      os << buf << ' ' << f << '\n';
    }
  });
}
}  // namespace

RoomSequenceInfo simulate_room(const RoomSettings& s, const std::filesystem::path& folder, const ProgressCallback& progress) {
  if (s.frame_count < 1 || s.frame_rate <= 0) throw InvalidArgument("RoomSettings: need frame_count >= 1 and frame_rate > 0");
  if (!std::filesystem::is_directory(folder)) throw IoError(folder, "output folder does not exist");
  for (const char* sub : {"rgb", "depth", "thermal", "mask"}) std::filesystem::create_directories(folder / sub);
  constexpr double depth_scale = 5000.0;
  RaycastScene scene = make_room_scene(s);
  RgbdCameraSettings rgbd = s.rgbd;
  rgbd.seed = s.seed;
  rgbd.parallel = s.parallel;
  ThermalCameraSettings thermal = s.thermal;
  thermal.seed = s.seed;
  thermal.parallel = s.parallel;
  RoomSequenceInfo info;
  std::vector<io::TumIndexFrame> index;
  std::vector<std::pair<double, std::string>> thermal_list, mask_list;
  for (int i = 0; i < s.frame_count; ++i) {
    const double t_rel = i / s.frame_rate, t = s.start_time + t_rel;
    pose_room_people(scene, s, t_rel);
    const Isometry3d T_world_camera = room_camera_pose(s, double(i) / s.frame_count);
    const RgbdFrame f = render_rgbd(scene, T_world_camera, rgbd, std::uint64_t(i));
    const Image<float> k = render_thermal(scene, T_world_camera, thermal, std::uint64_t(i));
    char name[64];
    std::snprintf(name, sizeof name, "%.6f.png", t);
    io::write_color_png(folder / "rgb" / name, f.color);
    io::write_depth_png(folder / "depth" / name, depth_to_raw(f.depth, depth_scale));
    io::write_depth_png(folder / "thermal" / name, thermal_to_raw(k));
    io::write_gray_png(folder / "mask" / name, f.dynamic_mask);
    for (auto m : f.dynamic_mask.pixels) info.dynamic_pixels += m > 0;
    io::TumIndexFrame fr;
    fr.timestamp = t;
    fr.rgb_file = std::string("rgb/") + name;
    fr.depth_file = std::string("depth/") + name;
    fr.T_world_camera = T_world_camera;
    index.push_back(fr);
    thermal_list.emplace_back(t, std::string("thermal/") + name);
    mask_list.emplace_back(t, std::string("mask/") + name);
    info.groundtruth.push_back({t, T_world_camera});
    if (progress) progress(std::size_t(i + 1), std::size_t(s.frame_count));
  }
  io::write_tum_index(folder, index);
  write_list(folder / "thermal.txt", "thermal images (16 bit, centikelvin)", thermal_list);
  write_list(folder / "mask.txt", "ground-truth dynamic masks (255 = moving person)", mask_list);
  nlohmann::json calib = camera_json(s.rgbd.intrinsics);  // top level: the RGB-D camera (read by rpk::io)
  calib["depth_scale"] = depth_scale;
  calib["units"] = "metres; depth PNG raw / depth_scale; thermal PNG raw / thermal_scale = kelvin";
  calib["thermal_scale"] = 100.0;
  calib["frame_rate"] = s.frame_rate;
  calib["cameras"] = {{"rgb", camera_json(s.rgbd.intrinsics)},
                      {"depth", camera_json(s.rgbd.intrinsics)},
                      {"thermal", camera_json(s.thermal.intrinsics)}};
  calib["extrinsics"] = {{"T_rgb_depth", matrix_rows(Isometry3d::Identity())}, {"T_rgb_thermal", matrix_rows(s.thermal.T_rgb_thermal)}};
  calib["frames"] = "camera x right, y down, z forward; groundtruth.txt holds T_world_rgb; world z up";
  const std::string text = calib.dump(2) + "\n";
  io::write_file_atomically(folder / "calib.json", [&](std::ostream& os) { os << text; });
  info.frames = std::size_t(s.frame_count);
  return info;
}

}  // namespace rpk::sim
