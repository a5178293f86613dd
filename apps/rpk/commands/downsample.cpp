// rpk downsample IN -o OUT: voxel-grid, random or uniform subsampling of a point cloud
// (flags -> VoxelDownsampleSettings / RandomSubsampleSettings / UniformSubsampleSettings -> one call).
#include <cstdio>
#include <memory>

#include "cli_arguments.hpp"
#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/core/timer.hpp"
#include "rpk/features/subsample.hpp"
#include "rpk/features/voxel_downsample.hpp"
#include "rpk/io/point_cloud_io.hpp"

namespace rpk::cli {
namespace {

struct DownsampleOptions {
  std::string input, output;
  float voxel = 0.0f;
  std::string mode = "centroid";
  std::size_t random = 0;
  double fraction = 0.0;
  std::size_t every = 0;
  std::uint64_t seed = 42;
};

void run_downsample(const DownsampleOptions& opt, const CommonOptions& common) {
  const int methods = (opt.voxel > 0.0f) + (opt.random > 0) + (opt.fraction > 0.0) + (opt.every > 0);
  if (methods != 1) throw CLI::ValidationError("downsample", "give exactly one of --voxel, --random, --fraction, --every");
  refuse_to_overwrite_input(opt.input, opt.output, "downsample");
  const Timer timer;
  const PointCloud cloud = io::read_point_cloud(opt.input);
  PointCloud out;
  std::size_t non_finite = 0;
  std::string method;
  if (opt.voxel > 0.0f) {
    VoxelDownsampleSettings s;
    s.voxel_size = opt.voxel;
    s.mode = opt.mode == "centroid" ? VoxelDownsampleMode::centroid : VoxelDownsampleMode::nearest_to_centroid;
    s.num_threads = common.threads;
    auto r = voxel_downsample(cloud, s);
    out = std::move(r.cloud);
    non_finite = r.num_non_finite;
    method = "voxel";
  } else if (opt.every > 0) {
    auto r = uniform_subsample(cloud, {.every = opt.every});
    out = std::move(r.cloud);
    non_finite = r.num_non_finite;
    method = "every";
  } else {
    auto r = random_subsample(cloud, {.count = opt.random, .fraction = opt.fraction, .seed = opt.seed});
    out = std::move(r.cloud);
    non_finite = r.num_non_finite;
    method = "random";
  }
  io::write_point_cloud(opt.output, out);
  if (common.json) {
    print_json({{"input", opt.input},
                {"output", opt.output},
                {"method", method},
                {"input_points", cloud.size()},
                {"output_points", out.size()},
                {"non_finite_skipped", non_finite},
                {"seconds", timer.seconds()}});
  } else if (!common.quiet) {
    std::printf("wrote %s: %zu of %zu points (%s)%s\n", opt.output.c_str(), out.size(), cloud.size(), method.c_str(),
                non_finite ? (", skipped " + std::to_string(non_finite) + " NaN/Inf points").c_str() : "");
  }
}

const RegisterCommand reg("downsample", [](CLI::App& app, CommonOptions& common) {
  auto opt = std::make_shared<DownsampleOptions>();
  auto* sub = app.add_subcommand(
      "downsample",
      "Reduce a point cloud: one point per voxel (--voxel), a random subset (--random N or --fraction F), or every K-th point "
      "(--every K). Give exactly one of them. Example: rpk downsample scan.ply -o small.ply --voxel 0.01");
  sub->add_option("input", opt->input, "Input point cloud (.ply, .pcd, .xyz, ...)")->required();
  sub->add_option("-o,--output", opt->output, "Output point cloud; format from the extension")->required();
  sub->add_option("--voxel", opt->voxel, "Voxel edge length [m] for voxel-grid downsampling")->check(CLI::PositiveNumber);
  sub->add_option("--mode", opt->mode,
                  "Voxel mode: centroid (mean of each voxel, attributes averaged) or nearest (the real point nearest the centroid)")
      ->check(CLI::IsMember({"centroid", "nearest"}))
      ->capture_default_str();
  sub->add_option("--random", opt->random, "Keep this many points, chosen at random")->check(CLI::PositiveNumber);
  sub->add_option("--fraction", opt->fraction, "Keep this share of the points, chosen at random, in (0, 1]")->check(CLI::Range(0.0, 1.0));
  sub->add_option("--every", opt->every, "Keep every K-th point")->check(CLI::PositiveNumber);
  sub->add_option("--seed", opt->seed, "Random seed for --random / --fraction")->capture_default_str();
  add_common_flags(*sub, common);
  sub->callback([opt, &common] { run_downsample(*opt, common); });
});

}  // namespace
}  // namespace rpk::cli
