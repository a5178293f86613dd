// Recognition side by side (issue 7): rpk vector pairs (thesis seed 003), rpk PPF (Drost et al. 2010,
// "Model globally, match locally"), OpenCV's surface_matching PPF3DDetector + ICP and PCL's
// PPFRegistration, on the same scenes with the same models in one run. Datasets: the ten Stanford bunny
// range scans (ground truth bun.conf), rpk's simulated bins (ground-truth poses), and the PCL milk carton in
// its cluttered scene (the model was cut out of that scene, so its ground-truth pose is the identity).
//
// Every scene gets the same common preprocessing (not timed for anyone): finite points, a voxel grid of
// 2.5 % of the smallest model diameter and removal of a dominant plane (the bin floor / table) holding
// > 20 % of the points. Each method then does its own normals, sampling, matching and refinement inside its
// timer. Per (scene, model) the best detection counts as correct when ADD (ADD-S for symmetric parts)
// < 10 % of the model diameter ("top-1"); for the rpk detectors the recall over visible instances is also
// counted (all detections); ppf_hv is rpk PPF with hypothesis verification (seed 003, chapter 5).
// One JSON line per run goes to --out, a summary table to stdout.
//
// Usage: bench_recognition_peers [--datasets bunny,bins,milk] [--methods vp,ppf,ppf_hv,opencv,pcl] [--bins N]
//        [--first-seed S] [--types a,b] [--threads T] [--repeat R] [--vp key=value,...] [--out FILE]
// --repeat runs every (scene, model, method) R times, the methods interleaved, and reports the median time
// (the machine's load varies by tens of percent between seconds). --vp overrides vector-pair detection
// settings for tuning, e.g. --vp max_hypotheses=10,scene_voxel=0.03.
#include <omp.h>

#include <opencv2/core.hpp>
#include <opencv2/surface_matching.hpp>
#include <opencv2/surface_matching/ppf_helpers.hpp>

#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/ppf.h>
#include <pcl/features/impl/ppf.hpp>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/ppf_registration.h>
#include <pcl/registration/impl/ppf_registration.hpp>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "rpk/io/range_scan_conf.hpp"
#include "rpk/core/random.hpp"
#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/recognition/bin_evaluation.hpp"
#include "rpk/recognition/ppf_detector.hpp"
#include "rpk/recognition/vector_pair_detector.hpp"
#include "rpk/recognition/vector_pair_model.hpp"
#include "rpk/search/kd_tree.hpp"
#include "rpk/sim/bin_scene.hpp"
#include "rpk/sim/mesh_tools.hpp"

namespace {

using namespace rpk;
using namespace rpk::recognition;
namespace fs = std::filesystem;

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ','))
    if (!x.empty()) out.push_back(x);
  return out;
}

struct Instance {
  Isometry3d T = Isometry3d::Identity();
  double visibility = 1.0;
};

struct SceneCase {
  std::string dataset, name;
  PointCloud prepared;  // common preprocessing applied
  /// Bins: the same voxel grid with the floor kept. rpk's detectors remove the whole bin structure (floor,
  /// walls, rims) themselves inside their timer; without the floor they could not tell a bin is there.
  PointCloud voxelled;
  Vector3f sensor = Vector3f::Zero();
  std::map<std::string, std::vector<Instance>> instances;  // by model name
};

struct ModelData {
  std::string name;
  bool symmetric = false;
  bool has_mesh = false;
  TriangleMesh mesh;
  PointCloud oriented;  // surface samples (or the given cloud) with outward normals: peers' model input
  PpfModel ppf;
  VectorPairModel vp;
  bool vp_ok = false;
  std::unique_ptr<cv::ppf_match_3d::PPF3DDetector> cv_detector;
  cv::Mat cv_model;
  pcl::PointCloud<pcl::PointNormal>::Ptr pcl_model;
  pcl::PPFHashMapSearch::Ptr pcl_search;
  double diameter = 0.0;
  std::map<std::string, double> train_seconds;
};

struct Run {
  std::string method;
  double seconds = 0.0;
  bool top1_correct = false;
  double top1_add = -1.0;  // fraction of the diameter, -1 = no detection
  double fitness = -1.0;   // milk: fraction of model points within the gate of a scene point
  int detections = 0, correct_detections = 0, visible = 0, found = 0;
  std::vector<std::pair<double, double>> det_scores;  // rpk: (score, ADD / D of the nearest instance)
  std::size_t scene_points = 0, plane_points_removed = 0;  // rpk: after downsampling / bin structure removed
  std::string stages;  // rpk: seconds per stage (preparation, matching, clustering, refinement, verification)
  bool has_pose = false;
  Isometry3d best = Isometry3d::Identity();
  std::string error;
};

// Common preprocessing: finite points, voxel grid, dominant plane removed when it is large. `voxelled`,
// when given, receives the cloud before the plane removal.
PointCloud prepare(const PointCloud& raw, double voxel, std::uint64_t seed, PointCloud* voxelled = nullptr) {
  VoxelDownsampleSettings vs;
  vs.voxel_size = float(voxel);
  PointCloud c;
  c.positions = voxel_downsample(remove_non_finite(raw), vs).cloud.positions;
  if (voxelled) *voxelled = c;
  if (c.size() < 10) return c;
  Rng rng(seed);
  const float gate = float(voxel);
  std::size_t best = 0;
  Vector3f bn = Vector3f::UnitZ();
  float bd = 0;
  for (int it = 0; it < 200; ++it) {
    const auto id = rng.sample_indices(c.size(), 3);
    Vector3f n = (c.positions[id[1]] - c.positions[id[0]]).cross(c.positions[id[2]] - c.positions[id[0]]);
    if (!(n.norm() > 1e-12f)) continue;
    n.normalize();
    const float d = -n.dot(c.positions[id[0]]);
    std::size_t cnt = 0;
    for (const auto& p : c.positions) cnt += std::abs(n.dot(p) + d) <= gate;
    if (cnt > best) {
      best = cnt;
      bn = n;
      bd = d;
    }
  }
  if (double(best) < 0.2 * double(c.size())) return c;
  PointCloud out;
  for (const auto& p : c.positions)
    if (std::abs(bn.dot(p) + bd) > gate) out.positions.push_back(p);
  return out;
}

Isometry3d from_matx(const cv::Matx44d& M) {
  Eigen::Matrix4d E;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) E(r, c) = M(r, c);
  return orthonormalized(Isometry3d(E));
}

double pose_error(const ModelData& m, const Isometry3d& T_est, const Isometry3d& T_gt) {
  return m.symmetric ? adds_error(m.ppf.cloud, T_est, T_gt) : add_error(m.ppf.cloud, T_est, T_gt);
}

// Scores a list of poses (best first) of model m against the scene's instances.
void score(const ModelData& m, const SceneCase& sc, const std::vector<Isometry3d>& poses, bool count_all, Run& run) {
  const auto it = sc.instances.find(m.name);
  const std::vector<Instance> none;
  const auto& inst = it == sc.instances.end() ? none : it->second;
  std::vector<char> found(inst.size(), 0);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    double best = 1e9;
    for (std::size_t i = 0; i < inst.size(); ++i) {
      const double e = pose_error(m, poses[k], inst[i].T) / m.diameter;
      best = std::min(best, e);
      if (e < 0.1 && (count_all || k == 0)) found[i] = 1;
    }
    if (k == 0) {
      run.has_pose = true;
      run.best = poses[0];
      run.top1_add = best;
      run.top1_correct = best < 0.1;
    }
    if (!count_all) break;
    run.correct_detections += best < 0.1;
    run.det_scores.push_back({0.0, best});
  }
  run.detections = count_all ? int(poses.size()) : std::min<int>(1, int(poses.size()));
  if (!count_all) run.correct_detections = run.top1_correct ? 1 : 0;
  for (std::size_t i = 0; i < inst.size(); ++i)
    if (inst[i].visibility > 0.25) {
      ++run.visible;
      run.found += found[i];
    }
}

double fitness(const ModelData& m, const Isometry3d& T, const KdTree& scene_tree, double gate) {
  int in = 0;
  for (const auto& p : m.ppf.cloud.positions) {
    Neighbor nb;
    const Vector3f q = (T * p.cast<double>()).cast<float>();
    in += scene_tree.nearest(q, nb) && nb.squared_distance <= float(gate * gate);
  }
  return m.ppf.cloud.empty() ? 0.0 : double(in) / double(m.ppf.cloud.size());
}

// ---- models ------------------------------------------------------------------------------------------

void train_all(ModelData& m, const std::set<std::string>& methods, int threads) {
  PpfTrainSettings ps;
  ps.parallel.num_threads = threads;
  double t0 = now();
  m.ppf = m.has_mesh ? train_ppf_model(m.mesh, m.name, ps) : train_ppf_model(m.oriented, m.name, ps);
  m.train_seconds["ppf"] = now() - t0;
  m.diameter = m.ppf.diameter;
  if (m.has_mesh) {
    TriangleMesh mesh = m.mesh;
    sim::orient_outward(mesh);
    m.oriented = sim::sample_surface(mesh, 8000, 1);
    m.oriented.labels.clear();
  }
  if (methods.count("vp")) {
    VectorPairTrainSettings vs;
    vs.parallel.num_threads = threads;
    t0 = now();
    try {
      m.vp = m.has_mesh ? train_vector_pair_model(m.mesh, m.name, vs) : train_vector_pair_model(m.oriented, m.name, vs);
      m.vp_ok = true;
    } catch (const std::exception& e) {
      std::cerr << "vp training of " << m.name << " failed: " << e.what() << "\n";
    }
    m.train_seconds["vp"] = now() - t0;
  }
  if (methods.count("opencv")) {
    m.cv_model = cv::Mat(int(m.oriented.size()), 6, CV_32F);
    for (std::size_t i = 0; i < m.oriented.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        m.cv_model.at<float>(int(i), k) = m.oriented.positions[i][k];
        m.cv_model.at<float>(int(i), 3 + k) = m.oriented.normals[i][k];
      }
    t0 = now();
    m.cv_detector = std::make_unique<cv::ppf_match_3d::PPF3DDetector>(0.05, 0.05, 30);
    m.cv_detector->trainModel(m.cv_model);
    m.train_seconds["opencv"] = now() - t0;
  }
  if (methods.count("pcl")) {
    t0 = now();
    m.pcl_model.reset(new pcl::PointCloud<pcl::PointNormal>);
    for (std::size_t i = 0; i < m.ppf.cloud.size(); ++i) {  // the tau_d-sampled oriented model points
      pcl::PointNormal p;
      p.x = m.ppf.cloud.positions[i].x();
      p.y = m.ppf.cloud.positions[i].y();
      p.z = m.ppf.cloud.positions[i].z();
      p.normal_x = m.ppf.cloud.normals[i].x();
      p.normal_y = m.ppf.cloud.normals[i].y();
      p.normal_z = m.ppf.cloud.normals[i].z();
      m.pcl_model->push_back(p);
    }
    pcl::PointCloud<pcl::PPFSignature>::Ptr features(new pcl::PointCloud<pcl::PPFSignature>);
    pcl::PPFEstimation<pcl::PointNormal, pcl::PointNormal, pcl::PPFSignature> est;
    est.setInputCloud(m.pcl_model);
    est.setInputNormals(m.pcl_model);
    est.compute(*features);
    m.pcl_search.reset(new pcl::PPFHashMapSearch(float(2.0 * M_PI / 30.0), float(0.05 * m.diameter)));
    m.pcl_search->setInputFeatureCloud(features);
    m.train_seconds["pcl"] = now() - t0;
  }
}

// ---- methods -----------------------------------------------------------------------------------------

// --vp overrides, applied to DetectSettings by name.
std::map<std::string, double> vp_overrides;

void apply_vp_overrides(DetectSettings& s) {
  for (const auto& [k, v] : vp_overrides) {
    if (k == "scene_voxel") s.scene_voxel = v;
    else if (k == "curvature_fraction") s.curvature_fraction = v;
    else if (k == "max_reference_points") s.max_reference_points = int(v);
    else if (k == "reference_points_per_model_area") s.reference_points_per_model_area = v;
    else if (k == "candidates_per_shell") s.candidates_per_shell = int(v);
    else if (k == "q2_per_q1") s.q2_per_q1 = int(v);
    else if (k == "max_bucket") s.max_bucket = int(v);
    else if (k == "max_occurrence") s.max_occurrence = v;
    else if (k == "voting_cells") s.voting_cells = int(v);
    else if (k == "max_hypotheses") s.max_hypotheses = int(v);
    else if (k == "hypotheses_per_model_area") s.hypotheses_per_model_area = v;
    else if (k == "icp_iterations") s.icp_iterations = int(v);
    else if (k == "icp_coarse_points") s.icp_coarse_points = int(v);
    else if (k == "initial_support_fraction") s.initial_support_fraction = v;
    else if (k == "rotation_cluster") s.rotation_cluster = v;
    else if (k == "translation_cell") s.translation_cell = v;
    else throw std::invalid_argument("--vp: unknown setting " + k);
  }
}

Run run_rpk(const std::string& method, const ModelData& m, const SceneCase& sc, int threads) {
  Run run;
  run.method = method;
  DetectResult r;
  const PointCloud& scene = sc.voxelled.empty() ? sc.prepared : sc.voxelled;
  const double t0 = now();
  if (method == "ppf" || method == "ppf_hv") {
    PpfDetectSettings s;
    s.verify_hypotheses = method == "ppf_hv";
    s.sensor_position = sc.sensor;
    s.parallel.num_threads = threads;
    r = detect_ppf(scene, {m.ppf}, s);
  } else {
    DetectSettings s;
    s.sensor_position = sc.sensor;
    s.parallel.num_threads = threads;
    apply_vp_overrides(s);
    r = detect_vector_pairs(scene, {m.vp}, s);
  }
  run.seconds = now() - t0;
  run.scene_points = r.scene_points;
  run.plane_points_removed = r.plane_points_removed;
  char buf[160];
  std::snprintf(buf, sizeof buf, "hits %zu prep %.3f match %.3f clust %.3f refine %.3f verify %.3f", r.matches, r.preparation_seconds, r.matching_seconds,
                r.clustering_seconds, r.refinement_seconds, r.verification_seconds);
  run.stages = buf;
  std::vector<Isometry3d> poses;
  for (const auto& d : r.detections) poses.push_back(d.T_scene_model);
  score(m, sc, poses, true, run);
  for (std::size_t k = 0; k < run.det_scores.size(); ++k) run.det_scores[k].first = r.detections[k].score;
  return run;
}

Run run_opencv(const ModelData& m, const SceneCase& sc) {
  Run run;
  run.method = "opencv";
  const double t0 = now();
  cv::Mat pc(int(sc.prepared.size()), 3, CV_32F);
  for (std::size_t i = 0; i < sc.prepared.size(); ++i)
    for (int k = 0; k < 3; ++k) pc.at<float>(int(i), k) = sc.prepared.positions[i][k];
  cv::Mat scene;
  cv::ppf_match_3d::computeNormalsPC3d(pc, scene, 15, true, cv::Vec3f(sc.sensor.x(), sc.sensor.y(), sc.sensor.z()));
  std::vector<cv::ppf_match_3d::Pose3DPtr> results;
  m.cv_detector->match(scene, results, 1.0 / 5.0, 0.05);
  std::vector<cv::ppf_match_3d::Pose3DPtr> top(results.begin(), results.begin() + std::min<std::ptrdiff_t>(5, std::ptrdiff_t(results.size())));
  if (!top.empty()) {
    cv::ppf_match_3d::ICP icp(100, 0.005f, 2.5f, 8);
    icp.registerModelToScene(m.cv_model, scene, top);
  }
  run.seconds = now() - t0;
  std::vector<Isometry3d> poses;
  for (const auto& p : top) poses.push_back(from_matx(p->pose));
  score(m, sc, poses, false, run);
  return run;
}

Run run_pcl(const ModelData& m, const SceneCase& sc) {
  Run run;
  run.method = "pcl";
  const double t0 = now();
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : sc.prepared.positions) xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::PointCloud<pcl::Normal> normals;
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(xyz);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setKSearch(15);
  ne.setViewPoint(sc.sensor.x(), sc.sensor.y(), sc.sensor.z());
  ne.compute(normals);
  pcl::PointCloud<pcl::PointNormal>::Ptr fine(new pcl::PointCloud<pcl::PointNormal>);
  for (std::size_t i = 0; i < xyz->size(); ++i) {
    if (!std::isfinite(normals[i].normal_x)) continue;
    pcl::PointNormal p;
    p.x = (*xyz)[i].x;
    p.y = (*xyz)[i].y;
    p.z = (*xyz)[i].z;
    p.normal_x = normals[i].normal_x;
    p.normal_y = normals[i].normal_y;
    p.normal_z = normals[i].normal_z;
    fine->push_back(p);
  }
  pcl::PointCloud<pcl::PointNormal>::Ptr coarse(new pcl::PointCloud<pcl::PointNormal>);
  pcl::VoxelGrid<pcl::PointNormal> vg;
  vg.setInputCloud(fine);
  const float leaf = float(0.05 * m.diameter);
  vg.setLeafSize(leaf, leaf, leaf);
  vg.filter(*coarse);
  for (auto& p : coarse->points) {  // averaged normals back to unit length
    const float n = std::sqrt(p.normal_x * p.normal_x + p.normal_y * p.normal_y + p.normal_z * p.normal_z);
    if (n > 0) {
      p.normal_x /= n;
      p.normal_y /= n;
      p.normal_z /= n;
    }
  }
  pcl::PPFRegistration<pcl::PointNormal, pcl::PointNormal> reg;
  reg.setSceneReferencePointSamplingRate(5);
  reg.setPositionClusteringThreshold(float(0.1 * m.diameter));
  reg.setRotationClusteringThreshold(0.35f);
  reg.setSearchMethod(m.pcl_search);
  reg.setInputSource(m.pcl_model);
  reg.setInputTarget(coarse);
  pcl::PointCloud<pcl::PointNormal> aligned;
  reg.align(aligned);
  run.seconds = now() - t0;
  const Isometry3d T(reg.getFinalTransformation().cast<double>());
  score(m, sc, {orthonormalized(T)}, false, run);
  return run;
}

// ---- datasets ----------------------------------------------------------------------------------------

fs::path shared_data() {
  if (const char* e = std::getenv("RPK_SHARED_DATA")) return e;
  return fs::path(RPK_BENCH_SOURCE_DIR) / ".." / "shared" / "data";
}

}  // namespace

int main(int argc, char** argv) {
  std::set<std::string> datasets{"bunny", "bins", "milk"};
  std::vector<std::string> methods{"vp", "ppf", "opencv", "pcl"};
  int bins = 5, threads = 2, repeat = 1;
  std::uint64_t first_seed = 1;
  std::vector<std::string> types{"flange", "l_bracket", "hex_nut"};
  std::string out_path = "recognition_peers.jsonl";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--datasets") {
      const auto d = split(v);
      datasets = std::set<std::string>(d.begin(), d.end());
    } else if (k == "--methods") methods = split(v);
    else if (k == "--bins") bins = std::stoi(v);
    else if (k == "--first-seed") first_seed = std::stoull(v);
    else if (k == "--types") types = split(v);
    else if (k == "--threads") threads = std::stoi(v);
    else if (k == "--out") out_path = v;
    else if (k == "--repeat") repeat = std::max(1, std::stoi(v));
    else if (k == "--vp")
      for (const auto& kv : split(v)) {
        const auto eq = kv.find('=');
        if (eq == std::string::npos) {
          std::cerr << "--vp: expected key=value, got " << kv << "\n";
          return 2;
        }
        vp_overrides[kv.substr(0, eq)] = std::stod(kv.substr(eq + 1));
      }
    else {
      std::cerr << "unknown flag " << k << "\n";
      return 2;
    }
  }
  const std::set<std::string> mset(methods.begin(), methods.end());
  omp_set_num_threads(threads);
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);  // PPFRegistration logs every cluster otherwise
  cv::setNumThreads(threads);
  std::ofstream out(out_path);
  const fs::path data = shared_data();

  // Models and scenes per dataset.
  std::map<std::string, std::unique_ptr<ModelData>> models;
  std::vector<SceneCase> scenes;
  auto model = [&](const std::string& name) -> ModelData& { return *models.at(name); };
  if (datasets.count("bunny")) {
    auto m = std::make_unique<ModelData>();
    m->name = "bunny";
    m->has_mesh = true;
    m->mesh = io::read_mesh(data / "stanford_bunny_scans/reconstruction/bun_zipper.ply");
    train_all(*m, mset, threads);
    const fs::path dir = data / "stanford_bunny_scans/data";
    for (const std::string f : {"bun000", "bun045", "bun090", "bun180", "bun270", "bun315", "chin", "ear_back", "top2", "top3"}) {
      SceneCase sc;
      sc.dataset = "bunny";
      sc.name = f;
      sc.prepared = prepare(io::read_point_cloud(dir / (f + ".ply")), 0.025 * m->diameter, 1);
      sc.sensor = Vector3f(0, 0, 1);  // range-scan frame: the scanner looks down -z
      sc.instances["bunny"] = {{rpk::io::range_scan_pose(dir / "bun.conf", f + ".ply").inverse(), 1.0}};
      scenes.push_back(std::move(sc));
    }
    models["bunny"] = std::move(m);
  }
  if (datasets.count("milk")) {
    auto m = std::make_unique<ModelData>();
    m->name = "milk";
    PointCloud cloud = remove_non_finite(io::read_point_cloud(data / "pcl_test_data/milk.pcd"));
    NormalSettings ns;  // the model is one view seen from the scene's sensor at the origin
    ns.k = 15;
    ns.viewpoint = Vector3f::Zero();
    estimate_normals(cloud, ns);
    for (auto& x : {&cloud}) {
      std::vector<std::size_t> keep;
      for (std::size_t i = 0; i < x->size(); ++i)
        if (x->normals[i].allFinite()) keep.push_back(i);
      *x = select(*x, keep);
    }
    cloud.curvatures.clear();
    m->oriented = cloud;
    train_all(*m, mset, threads);
    SceneCase sc;
    sc.dataset = "milk";
    sc.name = "milk_cartoon_all_small_clorox";
    sc.prepared = prepare(io::read_point_cloud(data / "pcl_test_data/milk_cartoon_all_small_clorox.pcd"), 0.025 * m->diameter, 1);
    sc.sensor = Vector3f::Zero();
    sc.instances["milk"] = {{Isometry3d::Identity(), 1.0}};  // the model was cut out of this scene
    scenes.push_back(std::move(sc));
    models["milk"] = std::move(m);
  }
  if (datasets.count("bins")) {
    for (int k = 0; k < bins; ++k) {
      sim::BinSettings bs = sim::bin_preset("small");
      bs.part_types = types;
      bs.seed = first_seed + std::uint64_t(k);
      bs.parallel.num_threads = threads;
      const sim::BinScene bin = sim::simulate_bin(bs);
      double dmin = 1e9;
      for (const auto& pm : bin.models) {
        if (!models.count(pm.name)) {
          auto m = std::make_unique<ModelData>();
          m->name = pm.name;
          m->symmetric = is_symmetric_part(pm.name);
          m->has_mesh = true;
          m->mesh = pm.mesh;
          train_all(*m, mset, threads);
          models[pm.name] = std::move(m);
        }
        dmin = std::min(dmin, model(pm.name).diameter);
      }
      SceneCase sc;
      sc.dataset = "bins";
      sc.name = "seed" + std::to_string(bs.seed);
      sc.prepared = prepare(bin.scan.cloud, 0.025 * dmin, bs.seed, &sc.voxelled);
      sc.sensor = bin.T_scene_scanner.translation().cast<float>();
      for (const auto& p : bin.parts) sc.instances[p.type].push_back({p.T_scene_model, p.visibility});
      scenes.push_back(std::move(sc));
    }
  }
  for (const auto& [name, m] : models) {
    out << "{\"kind\":\"model\",\"model\":\"" << name << "\",\"diameter\":" << m->diameter << ",\"ppf_points\":" << m->ppf.cloud.size()
        << ",\"ppf_pairs\":" << m->ppf.pairs() << ",\"vp_points\":" << m->vp.cloud.size() << ",\"vp_pairs\":" << m->vp.pairs.size();
    for (const auto& [meth, t] : m->train_seconds) out << ",\"train_" << meth << "\":" << t;
    out << "}\n";
  }

  // Runs: every scene x every model type it contains x every method.
  struct Agg {
    int runs = 0, runs_visible = 0, top1 = 0, visible = 0, found = 0, dets = 0, correct = 0;
    double seconds = 0;
  };
  std::map<std::pair<std::string, std::string>, Agg> agg;
  for (const auto& sc : scenes) {
    for (const auto& [mname, inst] : sc.instances) {
      const ModelData& m = model(mname);
      const KdTree tree = build_kd_tree(sc.prepared);
      // Every method R times, interleaved; the last run's result with the median time.
      std::map<std::string, Run> last;
      std::map<std::string, std::vector<double>> times;
      for (int rep = 0; rep < repeat; ++rep)
        for (const auto& meth : methods) {
          Run run;
          try {
            if (meth == "ppf" || meth == "ppf_hv") run = run_rpk(meth, m, sc, threads);
            else if (meth == "vp") {
              if (!m.vp_ok) continue;
              run = run_rpk("vp", m, sc, threads);
            } else if (meth == "opencv") run = run_opencv(m, sc);
            else if (meth == "pcl") run = run_pcl(m, sc);
            else continue;
          } catch (const std::exception& e) {
            run.method = meth;
            run.error = e.what();
          }
          times[meth].push_back(run.seconds);
          last[meth] = std::move(run);
        }
      for (const auto& meth : methods) {
        if (!last.count(meth)) continue;
        Run run = last[meth];
        auto& ts = times[meth];
        std::sort(ts.begin(), ts.end());
        run.seconds = ts[ts.size() / 2];
        if (sc.dataset == "milk" && run.has_pose) run.fitness = fitness(m, run.best, tree, 0.025 * m.diameter);
        out << "{\"kind\":\"run\",\"dataset\":\"" << sc.dataset << "\",\"scene\":\"" << sc.name << "\",\"model\":\"" << mname
            << "\",\"method\":\"" << meth << "\",\"threads\":" << threads << ",\"seconds\":" << run.seconds
            << ",\"top1_correct\":" << (run.top1_correct ? "true" : "false") << ",\"top1_add_over_d\":" << run.top1_add
            << ",\"detections\":" << run.detections << ",\"correct_detections\":" << run.correct_detections
            << ",\"fitness\":" << run.fitness << ",\"visible\":" << run.visible << ",\"found\":" << run.found << ",\"scene_points\":" << run.scene_points
            << ",\"plane_points_removed\":" << run.plane_points_removed << ",\"error\":\"" << run.error << "\",\"det\":[";
        for (std::size_t k = 0; k < run.det_scores.size(); ++k)
          out << (k ? "," : "") << "[" << run.det_scores[k].first << "," << run.det_scores[k].second << "]";
        out << "]}\n";
        out.flush();
        auto& a = agg[{sc.dataset, meth}];
        ++a.runs;
        if (run.visible > 0) {  // top-1 rate over runs whose model has a visible instance
          ++a.runs_visible;
          a.top1 += run.top1_correct;
        }
        a.visible += run.visible;
        a.found += run.found;
        a.dets += run.detections;
        a.correct += run.correct_detections;
        a.seconds += run.seconds;
        std::fprintf(stderr, "%-6s %-32s %-10s %-7s %7.3f s  top1 %s  ADD/D %.3f  found %d/%d  fit %.2f  pts %zu (-%zu) %s %s\n", sc.dataset.c_str(),
                     sc.name.c_str(), mname.c_str(), meth.c_str(), run.seconds, run.top1_correct ? "ok " : "no ", run.top1_add,
                     run.found, run.visible, run.fitness, run.scene_points, run.plane_points_removed, run.stages.c_str(), run.error.c_str());
      }
    }
  }
  std::printf("| dataset | method | runs | top-1 rate (ADD < 0.1 D, runs with a visible instance) | recall visible | precision | s / scene / model |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const auto& [key, a] : agg)
    std::printf("| %s | %s | %d | %.2f (%d/%d) | %d/%d | %d/%d | %.3f |\n", key.first.c_str(), key.second.c_str(), a.runs,
                a.runs_visible ? double(a.top1) / a.runs_visible : 0.0, a.top1, a.runs_visible, a.found, a.visible, a.correct, a.dets,
                a.runs ? a.seconds / a.runs : 0.0);
  return 0;
}
