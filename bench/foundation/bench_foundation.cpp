// Google Benchmark kernels of the rpk foundation, on the same files and thread counts as the peers
// (bench/peers/open3d_foundation.py, bench/peers/pcl_foundation.cpp):
//   read_ply, read_pcd  rpk::io::read_point_cloud on binary PLY / binary PCD
//   kdtree_build        rpk::KdTree over the positions (including the copy the tree owns)
//   knn30               KdTree::knn_batch: 30 neighbours of every point
//   voxel               voxel-grid downsampling, centroid per voxel
//   normals             rpk::estimate_normals, k = 30, its own k-d tree, oriented toward the origin, curvature
// Each benchmark runs its body once untimed (warm-up), then one timed iteration per repetition; use
// --benchmark_out=FILE --benchmark_out_format=json: the file holds every repetition (bench/make_tables.py
// takes their median, as the peers do), the console only the aggregates.
// Usage: rpk_bench_foundation [--benchmark_* flags] --input NAME PLY PCD VOXEL [--input ...]
//        [--threads 1,2] [--reps 5] [--kernels k1,k2]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "rpk/features/normals.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/io/point_cloud_io.hpp"
#include "rpk/search/kd_tree.hpp"

namespace {

struct Input {
  std::string name, ply, pcd;
  float voxel = 0.05f;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

// Registers NAME/kernel/threads:T. `setup` runs untimed before every timed call of `body` (it prepares a
// fresh argument); `body` returns the output size that is reported as a counter and cross-checked in the table.
void add(const std::string& input, const std::string& kernel, int threads, int reps,
         std::function<std::size_t()> body, std::function<void()> setup = {}) {
  auto warmed = std::make_shared<bool>(false);
  benchmark::RegisterBenchmark((input + "/" + kernel + "/threads:" + std::to_string(threads)).c_str(),
                               [=](benchmark::State& state) {
                                 std::size_t out = 0;
                                 if (!*warmed) {  // outside the timed loop
                                   if (setup) setup();
                                   out = body();
                                   *warmed = true;
                                 }
                                 for (auto _ : state) {
                                   if (setup) {
                                     state.PauseTiming();
                                     setup();
                                     state.ResumeTiming();
                                   }
                                   out = body();
                                   benchmark::DoNotOptimize(out);
                                 }
                                 state.counters["output_size"] = double(out);
                                 state.counters["threads"] = threads;
                               })
      ->Iterations(1)
      ->Repetitions(reps)
      ->DisplayAggregatesOnly(true)
      ->MeasureProcessCPUTime()  // cpu_time = CPU time of all threads, as the peers report it
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

bool wanted(const std::vector<std::string>& kernels, const std::string& k) {
  return kernels.empty() || std::find(kernels.begin(), kernels.end(), k) != kernels.end();
}

void register_input(const Input& in, const std::vector<int>& thread_counts, int reps,
                    const std::vector<std::string>& kernels) {
  // Shared by the kernels of this input; read once here (the read kernels re-read the files).
  auto cloud = std::make_shared<rpk::PointCloud>(rpk::io::read_point_cloud(in.pcd));
  for (const int threads : thread_counts) {
    if (wanted(kernels, "read_ply"))
      add(in.name, "read_ply", threads, reps, [in] { return rpk::io::read_point_cloud(in.ply).size(); });
    if (wanted(kernels, "read_pcd"))
      add(in.name, "read_pcd", threads, reps, [in] { return rpk::io::read_point_cloud(in.pcd).size(); });
    rpk::KdTreeSettings tree_settings;
    tree_settings.num_threads = threads;
    if (wanted(kernels, "kdtree_build"))
      add(in.name, "kdtree_build", threads, reps, [cloud, tree_settings] {
        const rpk::KdTree tree(cloud->positions, tree_settings);
        return tree.size();
      });
    if (wanted(kernels, "knn30")) {
      auto tree = std::make_shared<std::unique_ptr<rpk::KdTree>>();
      add(
          in.name, "knn30", threads, reps,
          [cloud, tree] { return (*tree)->knn_batch(cloud->positions, 30).num_queries(); },
          [cloud, tree, tree_settings] {
            if (!*tree) *tree = std::make_unique<rpk::KdTree>(cloud->positions, tree_settings);
          });
    }
    if (wanted(kernels, "voxel")) {
      rpk::VoxelDownsampleSettings settings;
      settings.voxel_size = in.voxel;
      settings.num_threads = threads;
      add(in.name, "voxel", threads, reps, [cloud, settings] { return rpk::voxel_downsample(*cloud, settings).cloud.size(); });
    }
    if (wanted(kernels, "normals")) {
      auto work = std::make_shared<rpk::PointCloud>();
      rpk::NormalSettings settings;
      settings.k = 30;
      settings.orientation = rpk::NormalOrientation::toward_viewpoint;  // as PCL does (viewpoint 0, 0, 0)
      settings.compute_curvature = true;                                // as PCL does
      settings.num_threads = threads;
      add(
          in.name, "normals", threads, reps,
          [work, settings] {
            rpk::estimate_normals(*work, settings);
            return work->normals.size();
          },
          [cloud, work] { *work = rpk::PointCloud(cloud->positions); });
    }
  }
}

int usage() {
  std::fprintf(stderr,
               "usage: rpk_bench_foundation [--benchmark_* flags] --input NAME PLY PCD VOXEL [--input ...] "
               "[--threads 1,2] [--reps 5] [--kernels read_ply,read_pcd,kdtree_build,knn30,voxel,normals]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);  // removes the --benchmark_* flags it knows
  std::vector<Input> inputs;
  std::vector<int> thread_counts{1, 2};
  std::vector<std::string> kernels;
  int reps = 5;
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
    } else {
      return usage();
    }
  }
  if (inputs.empty() || reps < 1) return usage();
  try {
    for (const Input& in : inputs) register_input(in, thread_counts, reps, kernels);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rpk_bench_foundation: %s\n", e.what());
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
