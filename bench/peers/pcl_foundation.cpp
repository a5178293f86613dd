// PCL peer for the foundation benchmarks (bench/BENCHMARK.md): times the same kernels as
// bench/foundation/bench_foundation.cpp on the same files with PCL 1.13, and prints medians as JSON.
//   kdtree_build  pcl::KdTreeFLANN::setInputCloud
//   knn30         30 nearest neighbours of every point (KdTreeFLANN::nearestKSearch, OpenMP over queries)
//   voxel         pcl::VoxelGrid (centroid per voxel)
//   normals       pcl::NormalEstimationOMP, k = 30, its own k-d tree (built inside compute())
//   read_ply      pcl::io::loadPLYFile, read_pcd  pcl::io::loadPCDFile
// Usage: rpk_peer_pcl_foundation --input NAME PLY PCD VOXEL [--input ...] [--threads 1,2] [--reps 5]
//        [--kernels k1,k2] [--out FILE]
#include <omp.h>

#include <pcl/common/io.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/pcl_config.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

struct Input {
  std::string name, ply, pcd;
  float voxel = 0.05f;
};

struct Result {
  std::string input, kernel;
  int threads = 1;
  std::vector<double> seconds;      // wall clock
  std::vector<double> cpu_seconds;  // process CPU time (all threads): less disturbed by other load
  std::size_t output_size = 0;  // points read / voxels kept / normals computed; a cross-check between tools
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

// Runs `body` reps times (after one untimed warm-up run) and keeps the wall-clock seconds of each run.
Result time_kernel(const std::string& input, const std::string& kernel, int threads, int reps,
                   const std::function<std::size_t()>& body) {
  Result r{input, kernel, threads, {}, {}, 0};
  r.output_size = body();  // warm-up: page cache, allocator, lazy initialisation
  for (int i = 0; i < reps; ++i) {
    const double c0 = process_cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    r.output_size = body();
    r.seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    r.cpu_seconds.push_back(process_cpu_seconds() - c0);
  }
  std::fprintf(stderr, "pcl  %-10s %-13s threads=%d median %.4f s (out %zu)\n", input.c_str(), kernel.c_str(),
               threads, median(r.seconds), r.output_size);
  return r;
}

Cloud::Ptr load_pcd(const std::string& path) {
  Cloud::Ptr cloud(new Cloud);
  if (pcl::io::loadPCDFile(path, *cloud) != 0) throw std::runtime_error("pcl: cannot read " + path);
  return cloud;
}

Cloud::Ptr load_ply(const std::string& path) {
  Cloud::Ptr cloud(new Cloud);
  if (pcl::io::loadPLYFile(path, *cloud) != 0) throw std::runtime_error("pcl: cannot read " + path);
  return cloud;
}

bool wanted(const std::vector<std::string>& kernels, const std::string& k) {
  return kernels.empty() || std::find(kernels.begin(), kernels.end(), k) != kernels.end();
}

std::vector<Result> run_input(const Input& in, const std::vector<int>& thread_counts, int reps,
                              const std::vector<std::string>& kernels) {
  std::vector<Result> results;
  const Cloud::Ptr cloud = load_pcd(in.pcd);
  for (const int threads : thread_counts) {
    omp_set_num_threads(threads);
    if (wanted(kernels, "read_ply"))
      results.push_back(time_kernel(in.name, "read_ply", threads, reps, [&] { return load_ply(in.ply)->size(); }));
    if (wanted(kernels, "read_pcd"))
      results.push_back(time_kernel(in.name, "read_pcd", threads, reps, [&] { return load_pcd(in.pcd)->size(); }));
    if (wanted(kernels, "kdtree_build"))
      results.push_back(time_kernel(in.name, "kdtree_build", threads, reps, [&] {
        pcl::KdTreeFLANN<pcl::PointXYZ> tree;
        tree.setInputCloud(cloud);
        return cloud->size();
      }));
    if (wanted(kernels, "knn30")) {
      pcl::KdTreeFLANN<pcl::PointXYZ> tree;
      tree.setInputCloud(cloud);
      constexpr int k = 30;
      const long n = static_cast<long>(cloud->size());
      // Same output as the other tools: every query's k indices and squared distances in one array.
      std::vector<int> all_indices(static_cast<std::size_t>(n) * k);
      std::vector<float> all_sq(static_cast<std::size_t>(n) * k);
      results.push_back(time_kernel(in.name, "knn30", threads, reps, [&] {
#pragma omp parallel num_threads(threads)
        {
          pcl::Indices idx(k);
          std::vector<float> sq(k);
#pragma omp for schedule(dynamic, 1024)
          for (long i = 0; i < n; ++i) {
            const int found = tree.nearestKSearch((*cloud)[static_cast<std::size_t>(i)], k, idx, sq);
            std::copy(idx.begin(), idx.begin() + found, all_indices.begin() + i * k);
            std::copy(sq.begin(), sq.begin() + found, all_sq.begin() + i * k);
          }
        }
        return static_cast<std::size_t>(n);
      }));
    }
    if (wanted(kernels, "voxel"))
      results.push_back(time_kernel(in.name, "voxel", threads, reps, [&] {
        pcl::VoxelGrid<pcl::PointXYZ> grid;
        grid.setInputCloud(cloud);
        grid.setLeafSize(in.voxel, in.voxel, in.voxel);
        Cloud out;
        grid.filter(out);
        return out.size();
      }));
    if (wanted(kernels, "normals"))
      results.push_back(time_kernel(in.name, "normals", threads, reps, [&] {
        pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimator(static_cast<unsigned>(threads));
        estimator.setInputCloud(cloud);
        estimator.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
        estimator.setKSearch(30);
        pcl::PointCloud<pcl::Normal> normals;
        estimator.compute(normals);
        return normals.size();
      }));
  }
  return results;
}

void write_json(std::ostream& os, const std::vector<Result>& results) {
  os << "{\n  \"tool\": \"pcl\",\n  \"version\": \"" << PCL_VERSION_PRETTY << "\",\n  \"results\": [\n";
  for (std::size_t i = 0; i < results.size(); ++i) {
    const Result& r = results[i];
    os << "    {\"input\": \"" << r.input << "\", \"kernel\": \"" << r.kernel << "\", \"threads\": " << r.threads
       << ", \"median_s\": " << median(r.seconds) << ", \"cpu_median_s\": " << median(r.cpu_seconds)
       << ", \"output_size\": " << r.output_size << ", \"seconds\": [";
    for (std::size_t j = 0; j < r.seconds.size(); ++j) os << (j ? ", " : "") << r.seconds[j];
    os << "]}" << (i + 1 < results.size() ? "," : "") << "\n";
  }
  os << "  ]\n}\n";
}

int usage() {
  std::fprintf(stderr,
               "usage: rpk_peer_pcl_foundation --input NAME PLY PCD VOXEL [--input ...] [--threads 1,2] "
               "[--reps 5] [--kernels read_ply,read_pcd,kdtree_build,knn30,voxel,normals] [--out FILE]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Input> inputs;
  std::vector<int> thread_counts{1, 2};
  std::vector<std::string> kernels;
  int reps = 5;
  std::string out_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--input" && i + 4 < argc) {
      inputs.push_back({argv[i + 1], argv[i + 2], argv[i + 3], std::stof(argv[i + 4])});
      i += 4;
    } else if (a == "--threads" && i + 1 < argc) {
      thread_counts.clear();
      for (const auto& t : split(argv[++i], ',')) thread_counts.push_back(std::stoi(t));
    } else if (a == "--reps" && i + 1 < argc) {
      reps = std::stoi(argv[++i]);
    } else if (a == "--kernels" && i + 1 < argc) {
      kernels = split(argv[++i], ',');
    } else if (a == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else {
      return usage();
    }
  }
  if (inputs.empty() || reps < 1) return usage();
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  try {
    std::vector<Result> all;
    for (const Input& in : inputs) {
      auto r = run_input(in, thread_counts, reps, kernels);
      all.insert(all.end(), r.begin(), r.end());
    }
    if (out_path.empty()) {
      write_json(std::cout, all);
    } else {
      std::ofstream f(out_path);
      write_json(f, all);
      if (!f) throw std::runtime_error("cannot write " + out_path);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rpk_peer_pcl_foundation: %s\n", e.what());
    return 1;
  }
  return 0;
}
