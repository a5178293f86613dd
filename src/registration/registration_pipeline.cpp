// register_clouds(): voxel filter -> normals -> (FPFH -> matching -> RANSAC / FGR) -> ICP.
#include "rpk/registration/registration_pipeline.hpp"

#include <cmath>

#include "rpk/core/error.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/features/fpfh.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"

namespace rpk::registration {
namespace {

bool is_global(RegistrationMethod m) { return m != RegistrationMethod::icp; }
bool refines(RegistrationMethod m) {
  return m == RegistrationMethod::icp || m == RegistrationMethod::ransac_icp || m == RegistrationMethod::fgr_icp;
}

void check_finite(const PointCloud& c, const char* which) {
  if (c.empty()) throw InvalidArgument(std::string(which) + " cloud is empty");
  if (c.is_organized()) return;  // invalid pixels are NaN by convention; ICP skips them
  for (std::size_t i = 0; i < c.size(); ++i)
    if (!c.positions[i].allFinite())
      throw InvalidArgument(std::string(which) + " cloud: point " + std::to_string(i) + " has a non-finite (NaN/Inf) coordinate");
}

PointCloud prepare(const PointCloud& in, const RegistrationPipelineSettings& s, bool need_normals, const char* which) {
  PointCloud c = s.voxel_size > 0.0 ? voxel_downsample(in, {float(s.voxel_size), VoxelDownsampleMode::centroid, s.num_threads}).cloud : in;
  if (c.empty()) throw InvalidArgument(std::string(which) + " cloud has no point left after the voxel filter");
  if (need_normals && !c.has_normals()) {
    if (!s.estimate_normals)
      throw InvalidArgument(std::string(which) + " cloud has no normals but the method needs them (pass --estimate-normals / set estimate_normals)");
    NormalSettings ns;
    const double r = s.normal_radius > 0.0 ? s.normal_radius : 2.0 * s.voxel_size;
    if (r > 0.0) {
      ns.k = 0;
      ns.radius = float(r);
      ns.max_neighbors = 30;
    } else {
      ns.k = 20;
    }
    ns.compute_curvature = false;
    ns.num_threads = s.num_threads;
    if (in.is_organized() && s.voxel_size <= 0.0) c = remove_non_finite(c);
    estimate_normals(c, ns);
  }
  return c;
}

}  // namespace

RegistrationPipelineResult register_clouds(const PointCloud& source_in, const PointCloud& target_in,
                                           const RegistrationPipelineSettings& s) {
  Timer total;
  check_finite(source_in, "source");
  check_finite(target_in, "target");
  if (s.voxel_size < 0.0 || !std::isfinite(s.voxel_size)) throw InvalidArgument("voxel_size must be >= 0 [m]");
  const bool global = is_global(s.method);
  const double feature_radius = s.feature_radius > 0.0 ? s.feature_radius : 5.0 * s.voxel_size;
  if (global && !(feature_radius > 0.0))
    throw InvalidArgument("global registration needs a voxel size (--voxel) or a feature radius to set the FPFH scale");
  IcpSettings icp_s = s.icp;
  icp_s.num_threads = s.num_threads;
  const IcpCost cost = icp_s.cost;
  const bool icp_needs_normals = refines(s.method) && (cost == IcpCost::point_to_plane || cost == IcpCost::symmetric_point_to_plane ||
                                                       cost == IcpCost::colored);
  const bool need_normals = global || icp_needs_normals;

  RegistrationPipelineResult res;
  Timer tp;
  const PointCloud source = prepare(source_in, s, need_normals, "source");
  const PointCloud target = prepare(target_in, s, need_normals, "target");
  res.seconds_preprocessing = tp.seconds();
  res.source_points = source.size();
  res.target_points = target.size();

  Isometry3d T = icp_s.initial_guess;
  if (global) {
    Timer tf;
    FpfhSettings fs;
    fs.radius = float(feature_radius);
    fs.num_threads = s.num_threads;
    const auto fa = compute_fpfh(source, fs);
    const auto fb = compute_fpfh(target, fs);
    const auto matches = match_features(fa.descriptors, fb.descriptors, {true, s.num_threads});
    res.seconds_features = tf.seconds();
    res.num_matches = matches.size();
    const double gate = 1.5 * (s.voxel_size > 0.0 ? s.voxel_size : feature_radius / 5.0);
    if (s.method == RegistrationMethod::ransac || s.method == RegistrationMethod::ransac_icp) {
      RansacSettings rs = s.ransac;
      if (!(rs.max_correspondence_distance > 0.0)) rs.max_correspondence_distance = gate;
      rs.num_threads = s.num_threads;
      res.global = ransac_registration(source, target, matches, rs);
    } else {
      FgrSettings fg = s.fgr;
      if (!(fg.max_correspondence_distance > 0.0)) fg.max_correspondence_distance = gate;
      fg.num_threads = s.num_threads;
      res.global = fgr_registration(source, target, matches, fg);
    }
    res.global.timings.features = res.seconds_features;
    res.T_target_source = res.global.T_target_source;
    res.fitness = res.global.fitness;
    res.rmse = res.global.rmse;
    res.success = res.global.success;
    res.message = res.global.message;
    if (!res.global.success) {
      res.seconds_total = total.seconds();
      return res;
    }
    T = res.global.T_target_source;
  }
  if (refines(s.method)) {
    icp_s.initial_guess = T;
    if (s.voxel_size > 0.0 && s.icp.max_correspondence_distance == IcpSettings{}.max_correspondence_distance)
      icp_s.max_correspondence_distance = 2.0 * s.voxel_size;  // the default gate follows the voxel size
    icp_s.estimate_normals = icp_s.estimate_normals || s.estimate_normals;
    res.icp = icp(source, target, icp_s);
    res.T_target_source = res.icp.T_target_source;
    res.fitness = res.icp.fitness;
    res.rmse = res.icp.rmse;
    res.success = res.icp.converged || res.icp.iterations == icp_s.max_iterations;
    res.message = res.icp.message;
  }
  res.seconds_total = total.seconds();
  return res;
}

RegistrationMethod parse_registration_method(const std::string& name) {
  if (name == "ransac") return RegistrationMethod::ransac;
  if (name == "fgr") return RegistrationMethod::fgr;
  if (name == "ransac+icp") return RegistrationMethod::ransac_icp;
  if (name == "fgr+icp") return RegistrationMethod::fgr_icp;
  parse_icp_cost(name);  // throws for unknown names
  return RegistrationMethod::icp;
}

const char* to_string(RegistrationMethod m) {
  switch (m) {
    case RegistrationMethod::icp: return "icp";
    case RegistrationMethod::ransac: return "ransac";
    case RegistrationMethod::fgr: return "fgr";
    case RegistrationMethod::ransac_icp: return "ransac+icp";
    case RegistrationMethod::fgr_icp: return "fgr+icp";
  }
  return "icp";
}

}  // namespace rpk::registration
