// Embree 3 ray casting scene: one triangle geometry per object, vertices posed into the scene frame,
// committed lazily before the first cast after a change. Normals come from our own triangle
// normals (outward by construction), not from Embree's Ng, so their orientation is unambiguous.
#include "rpk/sim/raycast_scene.hpp"

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <mutex>

#include "rpk/core/error.hpp"

namespace rpk::sim {
namespace {

RTCDevice shared_device() {
  // One device per process. No thread count here: Embree turns "threads=N" into a process-wide TBB
  // limit (tbb::global_control), which would leave every later rpk::parallel_for on one thread. The
  // builds run on one thread in ensure_committed instead.
  static RTCDevice device = rtcNewDevice("set_affinity=0");
  if (!device) throw Error("Embree: rtcNewDevice failed");
  return device;
}

}  // namespace

struct RaycastScene::Impl {
  struct Entry {
    SceneObject object;
    TriangleMesh model;
    std::vector<Eigen::Vector3f> normals_scene;
    RTCGeometry geometry = nullptr;
    unsigned geometry_id = 0;
  };
  RTCScene scene = nullptr;
  std::vector<Entry> entries;
  std::vector<int> object_of_geometry;
  mutable std::mutex commit_mutex;
  mutable bool dirty = true;

  Impl() {
    scene = rtcNewScene(shared_device());
    if (!scene) throw Error("Embree: rtcNewScene failed");
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  }
  ~Impl() {
    for (auto& e : entries)
      if (e.geometry) rtcReleaseGeometry(e.geometry);
    if (scene) rtcReleaseScene(scene);
  }

  void write_pose(Entry& e) {
    auto* v = static_cast<float*>(rtcGetGeometryBufferData(e.geometry, RTC_BUFFER_TYPE_VERTEX, 0));
    const Eigen::Matrix3f R = e.object.T_scene_model.linear().cast<float>();
    const Eigen::Vector3f t = e.object.T_scene_model.translation().cast<float>();
    for (std::size_t i = 0; i < e.model.vertices.size(); ++i) {
      const Eigen::Vector3f p = R * e.model.vertices[i] + t;
      v[3 * i] = p.x();
      v[3 * i + 1] = p.y();
      v[3 * i + 2] = p.z();
    }
    const auto n_model = triangle_normals(e.model);
    e.normals_scene.resize(n_model.size());
    for (std::size_t i = 0; i < n_model.size(); ++i) e.normals_scene[i] = R * n_model[i];
    rtcUpdateGeometryBuffer(e.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(e.geometry);
    dirty = true;
  }

  void ensure_committed() const {
    std::lock_guard<std::mutex> lock(commit_mutex);
    if (!dirty) return;
    // A single build thread keeps BVH construction (and thus tie-breaking between coincident
    // triangles) identical from run to run: Embree's TBB builder runs in the caller's arena.
    tbb::task_arena(1).execute([&] { rtcCommitScene(scene); });
    dirty = false;
  }
};

RaycastScene::RaycastScene() : impl_(std::make_unique<Impl>()) {}
RaycastScene::~RaycastScene() = default;
RaycastScene::RaycastScene(RaycastScene&&) noexcept = default;
RaycastScene& RaycastScene::operator=(RaycastScene&&) noexcept = default;

int RaycastScene::add(const TriangleMesh& mesh_model, const SceneObject& object) {
  mesh_model.check_consistent();
  if (mesh_model.empty()) throw InvalidArgument("RaycastScene::add: mesh '" + object.name + "' has no triangles");
  if (!is_finite(object.T_scene_model)) throw InvalidArgument("RaycastScene::add: pose of '" + object.name + "' is not finite");
  Impl::Entry e;
  e.object = object;
  e.model.vertices = mesh_model.vertices;
  e.model.triangles = mesh_model.triangles;
  e.geometry = rtcNewGeometry(shared_device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  if (!e.geometry) throw Error("Embree: rtcNewGeometry failed");
  rtcSetNewGeometryBuffer(e.geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                          e.model.vertices.size());
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(e.geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), e.model.triangles.size()));
  for (std::size_t i = 0; i < e.model.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) idx[3 * i + std::size_t(k)] = e.model.triangles[i][std::size_t(k)];
  rtcUpdateGeometryBuffer(e.geometry, RTC_BUFFER_TYPE_INDEX, 0);
  impl_->write_pose(e);
  e.geometry_id = rtcAttachGeometry(impl_->scene, e.geometry);
  if (impl_->object_of_geometry.size() <= e.geometry_id) impl_->object_of_geometry.resize(e.geometry_id + 1, -1);
  impl_->object_of_geometry[e.geometry_id] = int(impl_->entries.size());
  impl_->entries.push_back(std::move(e));
  impl_->dirty = true;
  return int(impl_->entries.size()) - 1;
}

void RaycastScene::set_pose(int index, const Isometry3d& T_scene_model) {
  if (index < 0 || std::size_t(index) >= impl_->entries.size())
    throw InvalidArgument("RaycastScene::set_pose: no object " + std::to_string(index));
  if (!is_finite(T_scene_model)) throw InvalidArgument("RaycastScene::set_pose: pose is not finite");
  auto& e = impl_->entries[std::size_t(index)];
  e.object.T_scene_model = T_scene_model;
  impl_->write_pose(e);
}

std::size_t RaycastScene::object_count() const { return impl_->entries.size(); }

const SceneObject& RaycastScene::object(int index) const {
  if (index < 0 || std::size_t(index) >= impl_->entries.size())
    throw InvalidArgument("RaycastScene::object: no object " + std::to_string(index));
  return impl_->entries[std::size_t(index)].object;
}

const TriangleMesh& RaycastScene::model_mesh(int index) const {
  object(index);
  return impl_->entries[std::size_t(index)].model;
}

TriangleMesh RaycastScene::posed_mesh(int index) const { return transformed(model_mesh(index), object(index).T_scene_model); }

RayHit RaycastScene::cast(const Ray& ray) const {
  impl_->ensure_committed();
  return cast_committed(ray);
}

RayHit RaycastScene::cast_committed(const Ray& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = ray.origin.x();
  rh.ray.org_y = ray.origin.y();
  rh.ray.org_z = ray.origin.z();
  rh.ray.dir_x = ray.direction.x();
  rh.ray.dir_y = ray.direction.y();
  rh.ray.dir_z = ray.direction.z();
  rh.ray.tnear = ray.t_min;
  rh.ray.tfar = ray.t_max;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  RayHit out;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  out.object = impl_->object_of_geometry[rh.hit.geomID];
  out.triangle = rh.hit.primID;
  out.distance = rh.ray.tfar;
  out.point = ray.origin + rh.ray.tfar * ray.direction;
  out.normal = impl_->entries[std::size_t(out.object)].normals_scene[rh.hit.primID];
  return out;
}

std::vector<RayHit> RaycastScene::cast(const std::vector<Ray>& rays, const ParallelSettings& parallel) const {
  impl_->ensure_committed();
  std::vector<RayHit> hits(rays.size());
  parallel_for(
      rays.size(),
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) hits[i] = cast_committed(rays[i]);
      },
      parallel);
  return hits;
}

Eigen::Vector3f RaycastScene::albedo_at(const RayHit& hit) const {
  if (!hit.hit()) return Eigen::Vector3f::Zero();
  const SceneObject& o = object(hit.object);
  if (o.checker_size <= 0) return o.albedo;
  const Eigen::Vector3d p = o.T_scene_model.inverse() * hit.point.cast<double>();
  const long parity = long(std::floor(p.x() / o.checker_size)) + long(std::floor(p.y() / o.checker_size)) +
                      long(std::floor(p.z() / o.checker_size));
  return (parity % 2 == 0) ? o.albedo : Eigen::Vector3f(0.45f * o.albedo);
}

}  // namespace rpk::sim
