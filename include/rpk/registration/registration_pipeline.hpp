#pragma once
// One call from two raw clouds to a pose: optional voxel filter, normals when the method needs them,
// then local ICP (any cost), global registration (FPFH + mutual matching + RANSAC or FGR), or global
// followed by ICP refinement. This is what `rpk register` and the benchmarks run.
#include <string>

#include "rpk/registration/correspondences.hpp"
#include "rpk/registration/fgr.hpp"
#include "rpk/registration/global_ransac.hpp"
#include "rpk/registration/icp.hpp"

namespace rpk::registration {

enum class RegistrationMethod {
  icp,          ///< local ICP with IcpSettings::cost from the initial guess
  ransac,       ///< FPFH + RANSAC
  fgr,          ///< FPFH + Fast Global Registration
  ransac_icp,   ///< FPFH + RANSAC, refined by ICP
  fgr_icp,      ///< FPFH + FGR, refined by ICP
};

struct RegistrationPipelineSettings {
  RegistrationMethod method = RegistrationMethod::icp;
  double voxel_size = 0.0;        ///< [m] voxel filter on both clouds first; 0 = none (global methods need > 0 or feature_radius)
  bool estimate_normals = false;  ///< compute missing normals (radius 2 x voxel, else k = 20); false: error if needed and absent
  double feature_radius = 0.0;    ///< [m] FPFH radius; 0 = 5 x voxel_size
  double normal_radius = 0.0;     ///< [m] normal radius; 0 = 2 x voxel_size (k = 20 without a voxel size)
  IcpSettings icp;                ///< local stage (initial_guess, cost, gates, kernel, ...)
  RansacSettings ransac;          ///< max_correspondence_distance 0 -> 1.5 x voxel_size
  FgrSettings fgr;                ///< max_correspondence_distance 0 -> 1.5 x voxel_size
  int num_threads = 0;            ///< applied to every stage
};

struct RegistrationPipelineResult {
  Isometry3d T_target_source = Isometry3d::Identity();
  bool success = false;             ///< ICP converged / global stage found a pose (and refinement ran)
  RegistrationResult icp;           ///< local stage (when run)
  GlobalRegistrationResult global;  ///< global stage (when run)
  std::size_t source_points = 0, target_points = 0;  ///< after the voxel filter
  std::size_t num_matches = 0;      ///< FPFH correspondences
  double fitness = 0.0;             ///< of the final pose (ICP gate, or the global gate)
  double rmse = 0.0;                ///< [m]
  double seconds_preprocessing = 0.0;  ///< [s] voxel filter, normals
  double seconds_features = 0.0;       ///< [s] FPFH + matching
  double seconds_total = 0.0;          ///< [s]
  std::string message;
};

/// Throws InvalidArgument on empty clouds, non-finite points, missing normals (without estimate_normals),
/// missing colours for coloured ICP, or a global method without a voxel size / feature radius.
RegistrationPipelineResult register_clouds(const PointCloud& source, const PointCloud& target,
                                           const RegistrationPipelineSettings& settings = {});

/// "icp" | "ransac" | "fgr" | "ransac+icp" | "fgr+icp"; ICP cost names (plane, gicp, colored, ...) select icp.
RegistrationMethod parse_registration_method(const std::string& name);
const char* to_string(RegistrationMethod method);

}  // namespace rpk::registration
