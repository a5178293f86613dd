// The `bin` scene: parts fall into a box under Bullet rigid-body dynamics (convex hull per part,
// static boxes for floor and walls) until every part is at rest, then the scanner and the RGB-D
// camera look down into the bin. Like the bin-picking data of the vector-pair thesis, poses and
// labels are exact; visibility is the fraction of sampled surface points the scanner measures.
#include "rpk/sim/bin_scene.hpp"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "rpk/core/error.hpp"
#include "rpk/core/random.hpp"
#include "rpk/io/atomic_file.hpp"
#include "rpk/io/image_io.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/sim/mesh_tools.hpp"
#include "rpk/sim/primitives.hpp"

namespace rpk::sim {
namespace {

// Bullet is tuned for objects of about a metre; parts are centimetres. Lengths are simulated in
// decimetres (and gravity scaled alike), which leaves the motion in time unchanged.
constexpr double kPhysicsScale = 10.0;

btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z())); }

Isometry3d looking_down(const Eigen::Vector3d& position) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();  // camera x = scene x, y = -y, z (view) = -z
  T.translation() = position;
  return T;
}

Eigen::Quaterniond random_rotation(Rng& rng) {  // Shoemake 1992, uniform on SO(3)
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(2 * M_PI * u3), a * std::sin(2 * M_PI * u2), a * std::cos(2 * M_PI * u2),
                            b * std::sin(2 * M_PI * u3));
}

struct Box {
  Eigen::Vector3d centre, size;
};

std::vector<Box> bin_boxes(const BinSettings& s) {
  const double bx = s.bin_size.x(), by = s.bin_size.y(), h = s.bin_size.z(), t = s.wall_thickness;
  return {{{0, 0, -0.5 * t}, {bx + 2 * t, by + 2 * t, t}},
          {{0.5 * (bx + t), 0, 0.5 * h}, {t, by + 2 * t, h}},
          {{-0.5 * (bx + t), 0, 0.5 * h}, {t, by + 2 * t, h}},
          {{0, 0.5 * (by + t), 0.5 * h}, {bx, t, h}},
          {{0, -0.5 * (by + t), 0.5 * h}, {bx, t, h}}};
}

void validate(const BinSettings& s) {
  if (s.part_count < 1) throw InvalidArgument("BinSettings.part_count must be >= 1");
  if (!(s.bin_size.array() > 0).all()) throw InvalidArgument("BinSettings.bin_size must be positive");
  if (s.time_step <= 0 || s.max_steps < 1) throw InvalidArgument("BinSettings: need time_step > 0 and max_steps >= 1");
  if (s.camera_height <= s.bin_size.z()) throw InvalidArgument("BinSettings.camera_height must be above the bin walls");
  if (s.visibility_samples < 1) throw InvalidArgument("BinSettings.visibility_samples must be >= 1");
}

}  // namespace

RgbdCameraSettings bin_rgbd_defaults() {
  RgbdCameraSettings s;
  s.intrinsics = PinholeCamera{.width = 640, .height = 480, .fx = 570.0, .fy = 570.0, .cx = 319.5, .cy = 239.5};
  return s;
}

BinSettings bin_preset(const std::string& name) {
  BinSettings s;
  if (name == "small") {
    s.part_count = 5;
    s.scanner.camera = PinholeCamera{.width = 320, .height = 240, .fx = 300.0, .fy = 300.0, .cx = 159.5, .cy = 119.5};
    s.rgbd.intrinsics = PinholeCamera{.width = 320, .height = 240, .fx = 285.0, .fy = 285.0, .cx = 159.5, .cy = 119.5};
    s.visibility_samples = 300;
  } else if (name == "medium") {
    s.part_count = 15;
  } else if (name == "large") {
    s.part_count = 40;
    s.bin_size = {0.40, 0.30, 0.15};
    s.camera_height = 0.75;
    s.max_steps = 9600;
    s.scanner.camera = PinholeCamera{.width = 1280, .height = 960, .fx = 1200.0, .fy = 1200.0, .cx = 639.5, .cy = 479.5};
    s.visibility_samples = 1000;
  } else {
    throw InvalidArgument("unknown bin preset '" + name + "' (known: small, medium, large)");
  }
  return s;
}

TriangleMesh bin_mesh(const BinSettings& settings) {
  TriangleMesh m;
  for (const auto& b : bin_boxes(settings)) {
    Isometry3d T = Isometry3d::Identity();
    T.translation() = b.centre;
    append(m, transformed(make_box(b.size), T));
  }
  return m;
}

BinScene simulate_bin(const BinSettings& s, const std::vector<PartModel>& catalogue, const ProgressCallback& progress) {
  validate(s);
  if (catalogue.empty()) throw InvalidArgument("simulate_bin: empty part catalogue");
  std::vector<const PartModel*> pool;
  if (s.part_types.empty()) {
    for (const auto& m : catalogue) pool.push_back(&m);
  } else {
    for (const auto& name : s.part_types) {
      auto it = std::find_if(catalogue.begin(), catalogue.end(), [&](const PartModel& m) { return m.name == name; });
      if (it == catalogue.end()) {
        std::string known;
        for (const auto& m : catalogue) known += (known.empty() ? "" : ", ") + m.name;
        throw InvalidArgument("BinSettings.part_types: unknown part '" + name + "' (known: " + known + ")");
      }
      pool.push_back(&*it);
    }
  }
  Rng rng(s.seed);
  const double S = kPhysicsScale;

  // Draw parts, their centres of mass and bounding radii.
  std::vector<const PartModel*> chosen;
  for (int i = 0; i < s.part_count; ++i) chosen.push_back(pool[std::size_t(rng.uniform_int(0, std::int64_t(pool.size()) - 1))]);
  std::map<const PartModel*, Eigen::Vector3d> centroid;
  double diameter = 0;
  for (const auto* m : chosen) {
    if (centroid.count(m)) continue;
    if (!check_closedness(m->mesh).watertight() || signed_volume(m->mesh) <= 0)
      throw InvalidArgument("simulate_bin: model '" + m->name + "' is not a closed, outward-oriented mesh");
    const Eigen::Vector3d c = solid_centroid(m->mesh);
    centroid[m] = c;
    for (const auto& v : m->mesh.vertices) diameter = std::max(diameter, 2.0 * (v.cast<double>() - c).norm());
  }

  // Bullet world.
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
  world.setGravity(btVector3(0, 0, btScalar(-9.81 * S)));
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<std::unique_ptr<btMotionState>> states;
  auto add_body = [&](std::unique_ptr<btCollisionShape> shape, double mass, const btTransform& T) {
    btVector3 inertia(0, 0, 0);
    if (mass > 0) shape->calculateLocalInertia(btScalar(mass), inertia);
    states.push_back(std::make_unique<btDefaultMotionState>(T));
    btRigidBody::btRigidBodyConstructionInfo info(btScalar(mass), states.back().get(), shape.get(), inertia);
    info.m_friction = btScalar(s.friction);
    info.m_restitution = btScalar(s.restitution);
    info.m_rollingFriction = btScalar(0.002 * S);
    info.m_spinningFriction = btScalar(0.002 * S);
    info.m_linearDamping = 0.05f;
    info.m_angularDamping = 0.3f;
    bodies.push_back(std::make_unique<btRigidBody>(info));
    shapes.push_back(std::move(shape));
    world.addRigidBody(bodies.back().get());
    return bodies.back().get();
  };
  for (const auto& b : bin_boxes(s)) {
    btTransform T;
    T.setIdentity();
    T.setOrigin(to_bt(S * b.centre));
    add_body(std::make_unique<btBoxShape>(to_bt(0.5 * S * b.size)), 0.0, T);
  }
  // Drop positions: a grid of cells one part diameter wide, stacked in layers above the walls.
  const int cols = std::max(1, int(s.bin_size.x() / diameter)), rows = std::max(1, int(s.bin_size.y() / diameter));
  const double cell_x = s.bin_size.x() / cols, cell_y = s.bin_size.y() / rows;
  std::vector<btRigidBody*> part_bodies;
  for (int i = 0; i < s.part_count; ++i) {
    const PartModel* m = chosen[std::size_t(i)];
    auto hull = std::make_unique<btConvexHullShape>();
    const Eigen::Vector3d c = centroid[m];
    for (const auto& v : m->mesh.vertices) hull->addPoint(to_bt(S * (v.cast<double>() - c)), false);
    hull->recalcLocalAabb();
    hull->optimizeConvexHull();
    hull->setMargin(btScalar(S * s.collision_margin));
    const int cell = i % (cols * rows), layer = i / (cols * rows);
    const double slack_x = std::max(0.0, 0.5 * (cell_x - diameter)), slack_y = std::max(0.0, 0.5 * (cell_y - diameter));
    const Eigen::Vector3d p(-0.5 * s.bin_size.x() + (cell % cols + 0.5) * cell_x + rng.uniform(-slack_x, slack_x),
                            -0.5 * s.bin_size.y() + (cell / cols + 0.5) * cell_y + rng.uniform(-slack_y, slack_y),
                            s.bin_size.z() + 0.5 * diameter + 0.01 + layer * 1.1 * diameter);
    const Eigen::Quaterniond q = random_rotation(rng);
    btTransform T;
    T.setOrigin(to_bt(S * p));
    T.setRotation(btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())));
    const double mass = s.density * signed_volume(m->mesh);
    btRigidBody* body = add_body(std::move(hull), mass, T);
    body->setCcdMotionThreshold(btScalar(0.1 * S * diameter));
    body->setCcdSweptSphereRadius(btScalar(0.2 * S * diameter));
    part_bodies.push_back(body);
  }
  BinScene out;
  out.settings = s;
  int calm = 0;
  for (out.physics_steps = 0; out.physics_steps < s.max_steps;) {
    world.stepSimulation(btScalar(s.time_step), 0, btScalar(s.time_step));
    ++out.physics_steps;
    bool all_calm = true;
    for (auto* b : part_bodies)
      if (b->getLinearVelocity().length() / S > s.rest_linear_velocity || b->getAngularVelocity().length() > s.rest_angular_velocity)
        all_calm = false;
    calm = all_calm ? calm + 1 : 0;
    out.final_max_speed = 0;
    for (std::size_t k = 0; k < part_bodies.size(); ++k) {
      const double v = part_bodies[k]->getLinearVelocity().length() / S;
      if (v >= out.final_max_speed) {
        out.final_max_speed = v;
        out.final_fastest_part = int(k);
      }
    }
    if (progress && out.physics_steps % 60 == 0) progress(std::size_t(out.physics_steps), std::size_t(s.max_steps));
    if (calm >= s.rest_steps) {
      out.at_rest = true;
      break;
    }
  }

  // Final poses.
  for (const auto& m : catalogue)
    if (centroid.count(&m)) out.models.push_back(m);
  for (int i = 0; i < s.part_count; ++i) {
    const PartModel* m = chosen[std::size_t(i)];
    btTransform T;
    part_bodies[std::size_t(i)]->getMotionState()->getWorldTransform(T);
    const btQuaternion q = T.getRotation();
    Isometry3d T_scene_com = Isometry3d::Identity();
    T_scene_com.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
    T_scene_com.translation() = Eigen::Vector3d(T.getOrigin().x(), T.getOrigin().y(), T.getOrigin().z()) / S;
    Isometry3d T_com_model = Isometry3d::Identity();
    T_com_model.translation() = -centroid[m];
    BinPart part;
    part.type = m->name;
    part.class_id = m->class_id;
    part.instance_id = i + 1;
    part.T_scene_model = T_scene_com * T_com_model;
    out.parts.push_back(part);
  }
  for (auto& b : bodies) world.removeRigidBody(b.get());

  // Sensors.
  out.T_scene_scanner = looking_down({-0.5 * s.scanner.projector_in_camera.x(), 0, s.camera_height});
  out.T_scene_camera = looking_down({0, 0, s.camera_height});
  out.camera = s.rgbd.intrinsics;
  RaycastScene scene = make_bin_raycast_scene(out);
  out.scan = scan_structured_light(scene, out.T_scene_scanner, s.scanner);
  out.rgbd = render_rgbd(scene, out.T_scene_camera, s.rgbd, 0);

  // Visibility: share of area-uniform surface samples that the scanner measures (seen by camera and projector).
  const Eigen::Vector3f cam_origin = out.T_scene_scanner.translation().cast<float>();
  const Eigen::Vector3f projector = (out.T_scene_scanner * s.scanner.projector_in_camera).cast<float>();
  const Isometry3d T_scanner_scene = out.T_scene_scanner.inverse();
  const double cos_max = std::cos(s.scanner.max_incidence_angle);
  for (std::size_t i = 0; i < out.parts.size(); ++i) {
    BinPart& part = out.parts[i];
    const int object = int(i) + 1;  // object 0 is the bin
    const PointCloud samples = sample_surface(scene.model_mesh(object), std::size_t(s.visibility_samples), s.seed * 1000003u + i);
    const auto seen = parallel_reduce(
        samples.size(), std::size_t(0),
        [&](std::size_t b, std::size_t e) {
          std::size_t count = 0;
          for (std::size_t k = b; k < e; ++k) {
            const Eigen::Vector3f p = (part.T_scene_model * samples.positions[k].cast<double>()).cast<float>();
            const Eigen::Vector3f n = (part.T_scene_model.linear() * samples.normals[k].cast<double>()).cast<float>();
            const auto px = s.scanner.camera.project(T_scanner_scene * p.cast<double>());
            if (!px || px->x() < -0.5 || px->y() < -0.5 || px->x() > s.scanner.camera.width - 0.5 ||
                px->y() > s.scanner.camera.height - 0.5)
              continue;
            if (n.dot((cam_origin - p).normalized()) < cos_max || n.dot((projector - p).normalized()) < cos_max) continue;
            const Eigen::Vector3f lifted = p + 1e-4f * n;  // keep the ray's end off its own triangle
            if (visible_from(scene, cam_origin, lifted, object, 1e-3f) && visible_from(scene, projector, lifted, object, 1e-3f))
              ++count;
          }
          return count;
        },
        [](std::size_t a, std::size_t b) { return a + b; }, {s.parallel.num_threads, 64});
    part.visibility = double(seen) / double(samples.size());
  }
  return out;
}

RaycastScene make_bin_raycast_scene(const BinScene& bin) {
  RaycastScene scene;
  SceneObject box;
  box.name = "bin";
  box.albedo = {0.25f, 0.35f, 0.55f};
  scene.add(bin_mesh(bin.settings), box);
  for (const auto& part : bin.parts) {
    auto it = std::find_if(bin.models.begin(), bin.models.end(), [&](const PartModel& m) { return m.name == part.type; });
    if (it == bin.models.end()) throw InvalidArgument("make_bin_raycast_scene: no model for part type '" + part.type + "'");
    SceneObject o;
    o.name = part.type;
    o.instance_id = part.instance_id;
    o.class_id = part.class_id;
    o.T_scene_model = part.T_scene_model;
    const float tint = 0.05f * float(part.class_id % 5);
    o.albedo = {0.70f - tint, 0.70f, 0.72f + tint};
    scene.add(it->mesh, o);
  }
  return scene;
}

namespace {
nlohmann::json matrix_rows(const Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(T.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}
nlohmann::json intrinsics_json(const PinholeCamera& c) {
  return {{"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}};
}
}  // namespace

void write_bin_scene(const BinScene& bin, const std::filesystem::path& folder) {
  if (!std::filesystem::is_directory(folder)) throw IoError(folder, "output folder does not exist");
  io::WriteCloudSettings cloud_settings;
  cloud_settings.write_normals = false;
  io::write_point_cloud(folder / "scene.ply", bin.scan.cloud, cloud_settings);
  constexpr double depth_scale = 5000.0;
  io::write_depth_png(folder / "depth.png", depth_to_raw(bin.rgbd.depth, depth_scale));
  io::write_color_png(folder / "color.png", bin.rgbd.color);
  std::filesystem::create_directories(folder / "models");
  for (const auto& m : bin.models) io::write_mesh(folder / "models" / (m.name + ".ply"), m.mesh);
  nlohmann::json j;
  j["units"] = "metres";
  j["frame"] = "scene: origin at the centre of the bin floor, z up";
  j["seed"] = bin.settings.seed;
  j["physics_steps"] = bin.physics_steps;
  j["at_rest"] = bin.at_rest;
  j["bin_size"] = {bin.settings.bin_size.x(), bin.settings.bin_size.y(), bin.settings.bin_size.z()};
  j["depth_scale"] = depth_scale;
  j["camera"] = {{"intrinsics", intrinsics_json(bin.camera)}, {"T_scene_camera", matrix_rows(bin.T_scene_camera)}};
  j["scanner"] = {{"intrinsics", intrinsics_json(bin.settings.scanner.camera)},
                  {"T_scene_scanner", matrix_rows(bin.T_scene_scanner)},
                  {"projector_in_camera",
                   {bin.settings.scanner.projector_in_camera.x(), bin.settings.scanner.projector_in_camera.y(),
                    bin.settings.scanner.projector_in_camera.z()}},
                  {"points", bin.scan.cloud.size()}};
  nlohmann::json classes = nlohmann::json::array();
  for (const auto& m : bin.models) classes.push_back({{"class", m.class_id}, {"type", m.name}, {"model", "models/" + m.name + ".ply"}});
  j["classes"] = classes;
  nlohmann::json parts = nlohmann::json::array();
  for (const auto& p : bin.parts)
    parts.push_back({{"instance", p.instance_id},
                     {"type", p.type},
                     {"class", p.class_id},
                     {"T_scene_model", matrix_rows(p.T_scene_model)},
                     {"visibility", p.visibility}});
  j["parts"] = parts;
  const std::string text = j.dump(2) + "\n";
  io::write_file_atomically(folder / "scene.json", [&](std::ostream& os) { os << text; });
}

}  // namespace rpk::sim
