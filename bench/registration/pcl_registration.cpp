// PCL peer of the registration benchmark: runs PCL 1.13's ICP family, FPFH and prerejective RANSAC on the
// pairs of pairs.json (written by open3d_registration.py prepare, the same files rpk and Open3D read) and
// writes one JSON line per (pair, method) in the format of bench_registration_pairs, peer "pcl":
//   point_to_point  pcl::IterativeClosestPoint (SVD step)
//   point_to_plane  pcl::IterativeClosestPointWithNormals (linear least-squares point-to-plane step)
//   gicp            pcl::GeneralizedIterativeClosestPoint (k = 20 covariances, its own BFGS inner loop)
//   fpfh            pcl::FPFHEstimationOMP, radius 5 voxels (PCL has no neighbour cap), per cloud
//   ransac          pcl::SampleConsensusPrerejective (3 samples, nearest feature, edge similarity 0.9,
//                   inlier gate 1.5 voxels, inlier fraction 0.25), without the FPFH time
// Local ICP uses the same gate (pair max_distance), at most 30 iterations, and convergence at a pose
// change below 1e-6 m / 1e-6 rad or a relative MSE change below 1e-6 (as rpk and Open3D are set up).
// Usage: rpk_peer_pcl_registration PAIRS.json OUT.jsonl [threads] [ransac_iterations]
// GCC 12 reports false -Warray-bounds positives inside Eigen's SSE code instantiated from PCL's GICP /
// prerejective templates; they are not in our code, so silence that one diagnostic for this peer file.
#pragma GCC diagnostic ignored "-Warray-bounds"
#include <omp.h>

#include <pcl/features/fpfh_omp.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "rpk/io/point_cloud_io.hpp"

namespace {

using PointN = pcl::PointNormal;
using CloudN = pcl::PointCloud<PointN>;
using CloudXYZ = pcl::PointCloud<pcl::PointXYZ>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

Eigen::Matrix4d from16(const nlohmann::json& a) {
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = a.at(std::size_t(i)).get<double>();
  return M;
}

template <class Reg>
void set_icp_criteria(Reg& r, double max_distance) {
  r.setMaxCorrespondenceDistance(max_distance);
  r.setMaximumIterations(30);
  r.setTransformationEpsilon(1e-12);                 // squared translation [m^2]: 1e-6 m
  r.setTransformationRotationEpsilon(1.0 - 5e-13);   // cos(angle): about 1e-6 rad
  r.setEuclideanFitnessEpsilon(1e-6);                // relative MSE change
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: rpk_peer_pcl_registration PAIRS.json OUT.jsonl [threads] [ransac_iterations]\n");
    return 2;
  }
  const int threads = argc > 3 ? std::atoi(argv[3]) : 1;
  const int ransac_iterations = argc > 4 ? std::atoi(argv[4]) : 100000;
  omp_set_num_threads(threads);
  const auto pairs = nlohmann::json::parse(std::ifstream(argv[1]))["pairs"];
  std::ofstream out(argv[2]);
  std::map<std::string, CloudN::Ptr> cache;
  auto load = [&](const std::string& p) {
    auto it = cache.find(p);
    if (it == cache.end()) {
      // Read with rpk's reader: pcl::io::loadPLYFile does not convert the double coordinates Open3D writes.
      const rpk::PointCloud r = rpk::io::read_point_cloud(p);
      CloudN::Ptr c(new CloudN);
      c->resize(r.size());
      for (std::size_t i = 0; i < r.size(); ++i) {
        PointN& q = (*c)[i];
        q.x = r.positions[i].x();
        q.y = r.positions[i].y();
        q.z = r.positions[i].z();
        const Eigen::Vector3f n = r.has_normals() ? r.normals[i] : Eigen::Vector3f::Zero();
        q.normal_x = n.x();
        q.normal_y = n.y();
        q.normal_z = n.z();
        q.curvature = 0.0f;
      }
      it = cache.emplace(p, c).first;
    }
    return it->second;
  };
  auto emit = [&](const nlohmann::json& pair, const std::string& method, double seconds, const Eigen::Matrix4d& T, double fitness,
                  std::size_t points) {
    const Eigen::Matrix4d gt = from16(pair["gt"]);
    const Eigen::Matrix3d D = T.topLeftCorner<3, 3>().transpose() * gt.topLeftCorner<3, 3>();
    const double c = std::max(-1.0, std::min(1.0, (D.trace() - 1.0) / 2.0));
    const double rot = std::acos(c) * 180.0 / M_PI;
    const double tr = (T.topRightCorner<3, 1>() - gt.topRightCorner<3, 1>()).norm();
    out << nlohmann::json{{"peer", "pcl"},      {"pair", pair["name"]}, {"kind", pair["kind"]}, {"method", method},
                          {"seconds", seconds}, {"rot_err_deg", rot},  {"trans_err", tr},     {"fitness", fitness},
                          {"points", points}}
               .dump()
        << "\n";
    out.flush();
  };
  for (const auto& pair : pairs) {
    const CloudN::Ptr src = load(pair["source"]);
    const CloudN::Ptr tgt = load(pair["target"]);
    // local_large: the room views at the 10k / 100k / 1M scales, point-to-plane and GICP only, method
    // names with "@scale" as the rpk and Open3D drivers write them.
    const bool large = pair["kind"] == "local_large";
    if (pair["kind"] == "local" || large) {
      const double d = pair["max_distance"].get<double>();
      const Eigen::Matrix4f init = from16(pair["init"]).cast<float>();
      const std::string suffix = large ? "@" + pair["scale"].get<std::string>() : "";
      CloudN aligned;
      if (!large) {
        const double t = now();
        pcl::IterativeClosestPoint<PointN, PointN> icp;
        set_icp_criteria(icp, d);
        icp.setInputSource(src);
        icp.setInputTarget(tgt);
        icp.align(aligned, init);
        emit(pair, "point_to_point", now() - t, icp.getFinalTransformation().cast<double>(), icp.getFitnessScore(d), src->size());
      }
      {
        const double t = now();
        pcl::IterativeClosestPointWithNormals<PointN, PointN> icp;
        set_icp_criteria(icp, d);
        icp.setInputSource(src);
        icp.setInputTarget(tgt);
        icp.align(aligned, init);
        emit(pair, "point_to_plane" + suffix, now() - t, icp.getFinalTransformation().cast<double>(), icp.getFitnessScore(d), src->size());
      }
      {
        CloudXYZ::Ptr s(new CloudXYZ), g(new CloudXYZ);
        pcl::copyPointCloud(*src, *s);
        pcl::copyPointCloud(*tgt, *g);
        CloudXYZ a;
        const double t = now();
        pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
        set_icp_criteria(gicp, d);
        gicp.setCorrespondenceRandomness(20);
        gicp.setInputSource(s);
        gicp.setInputTarget(g);
        gicp.align(a, init);
        emit(pair, "gicp" + suffix, now() - t, gicp.getFinalTransformation().cast<double>(), gicp.getFitnessScore(d), src->size());
      }
    } else if (pair["kind"] == "global") {  // (PCL has no coloured ICP: coloured pairs are skipped)
      const double v = pair["voxel"].get<double>();
      Features::Ptr fs(new Features), ft(new Features);
      const double tf = now();
      for (auto [cloud, feat] : {std::pair{src, fs}, std::pair{tgt, ft}}) {
        pcl::FPFHEstimationOMP<PointN, PointN, pcl::FPFHSignature33> est(threads);
        est.setInputCloud(cloud);
        est.setInputNormals(cloud);
        est.setSearchMethod(pcl::search::KdTree<PointN>::Ptr(new pcl::search::KdTree<PointN>));
        est.setRadiusSearch(5 * v);
        est.compute(*feat);
      }
      out << nlohmann::json{{"peer", "pcl"}, {"pair", pair["name"]}, {"kind", "fpfh"}, {"method", "fpfh"},
                            {"seconds", (now() - tf) / 2}, {"points", src->size()}}
                 .dump()
          << "\n";
      const double t = now();
      pcl::SampleConsensusPrerejective<PointN, PointN, pcl::FPFHSignature33> sac;
      sac.setInputSource(src);
      sac.setSourceFeatures(fs);
      sac.setInputTarget(tgt);
      sac.setTargetFeatures(ft);
      sac.setMaximumIterations(ransac_iterations);
      sac.setNumberOfSamples(3);
      sac.setCorrespondenceRandomness(1);
      sac.setSimilarityThreshold(0.9f);
      sac.setMaxCorrespondenceDistance(1.5 * v);
      sac.setInlierFraction(0.25f);
      CloudN aligned;
      sac.align(aligned);
      Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
      if (sac.hasConverged()) T = sac.getFinalTransformation().cast<double>();
      emit(pair, "ransac", now() - t, T, sac.hasConverged() ? sac.getFitnessScore(1.5 * v) : 0.0, src->size());
    }
  }
  return 0;
}
