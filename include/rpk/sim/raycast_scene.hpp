#pragma once
// A ray-casting scene over Embree 3 (Wald et al. 2014, "Embree: a kernel framework for efficient
// CPU ray tracing"), hidden behind a pimpl: posed triangle meshes with instance id, class id,
// albedo and temperature; rays return the first hit's distance, triangle normal and object.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "rpk/core/parallel.hpp"
#include "rpk/core/transforms.hpp"
#include "rpk/core/triangle_mesh.hpp"

namespace rpk::sim {

/// Properties of one object in a scene.
struct SceneObject {
  std::string name;                   ///< e.g. part type ("hex_nut") or "wall"
  int instance_id = -1;               ///< label written to clouds and masks; -1 = background
  int class_id = -1;                  ///< -1 = background / structure
  Isometry3d T_scene_model = Isometry3d::Identity();
  Eigen::Vector3f albedo{0.7f, 0.7f, 0.7f};  ///< RGB reflectance in [0, 1]
  double temperature = 293.15;        ///< [K] surface temperature seen by the thermal camera
  double checker_size = 0.0;          ///< [m] procedural checker texture in the model frame, 0 = plain
  bool dynamic = false;               ///< moves between frames (people): marked in ground-truth masks
};

struct Ray {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f direction = Eigen::Vector3f::UnitZ();  ///< unit length: distances are then metres
  float t_min = 0.0f;                                    ///< [m]
  float t_max = std::numeric_limits<float>::infinity();  ///< [m]
};

struct RayHit {
  float distance = std::numeric_limits<float>::infinity();  ///< [m] along the ray; inf = miss
  Eigen::Vector3f point = Eigen::Vector3f::Zero();          ///< scene frame
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();         ///< outward triangle normal, scene frame
  int object = -1;                                          ///< index of the object hit
  std::uint32_t triangle = 0;
  bool hit() const { return object >= 0; }
};

class RaycastScene {
 public:
  RaycastScene();
  ~RaycastScene();
  RaycastScene(RaycastScene&&) noexcept;
  RaycastScene& operator=(RaycastScene&&) noexcept;
  RaycastScene(const RaycastScene&) = delete;
  RaycastScene& operator=(const RaycastScene&) = delete;

  /// Adds a mesh (model frame) posed by object.T_scene_model; returns its object index.
  int add(const TriangleMesh& mesh_model, const SceneObject& object);
  /// Moves an object (its mesh is re-posed; the acceleration structure is rebuilt on the next cast).
  void set_pose(int object, const Isometry3d& T_scene_model);

  std::size_t object_count() const;
  const SceneObject& object(int index) const;
  const TriangleMesh& model_mesh(int index) const;
  /// The object's mesh in the scene frame.
  TriangleMesh posed_mesh(int index) const;

  RayHit cast(const Ray& ray) const;
  /// Many rays in parallel (results in ray order, independent of the thread count).
  std::vector<RayHit> cast(const std::vector<Ray>& rays, const ParallelSettings& parallel = {}) const;
  /// Albedo at a hit: the object's albedo, modulated by its checker texture when it has one.
  Eigen::Vector3f albedo_at(const RayHit& hit) const;

 private:
  RayHit cast_committed(const Ray& ray) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rpk::sim
