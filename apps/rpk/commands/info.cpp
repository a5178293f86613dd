// rpk info FILE: what a point cloud or mesh file holds (format, encoding, counts, attributes, bounds).
#include <cmath>
#include <cstdio>

#include "command.hpp"
#include "json_output.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"

namespace rpk::cli {
namespace {

struct InfoOptions {
  std::string file;
};

void run_info(const InfoOptions& opt, const CommonOptions& common) {
  const io::FileFormatInfo format = io::describe_file(opt.file);
  PointCloud cloud;
  std::size_t triangles = 0;
  const bool is_ply = format.format == "PLY";
  if (!format.is_mesh || is_ply) cloud = io::read_point_cloud(opt.file);  // PLY keeps every vertex attribute
  if (format.is_mesh) {
    const TriangleMesh mesh = io::read_mesh(opt.file);
    triangles = mesh.triangles.size();
    if (!is_ply) cloud = vertices_as_cloud(mesh);
  }
  std::size_t non_finite = 0;
  for (const auto& p : cloud.positions) non_finite += !p.allFinite();
  if (common.json) {
    nlohmann::json j = cloud_summary_json(cloud);
    j["file"] = opt.file;
    j["format"] = format.format;
    j["encoding"] = format.encoding;
    j["non_finite"] = non_finite;
    j["mesh"] = format.is_mesh;
    if (format.is_mesh) j["triangles"] = triangles;
    print_json(j);
    return;
  }
  if (common.quiet) return;
  std::printf("file:        %s\n", opt.file.c_str());
  std::printf("format:      %s (%s)\n", format.format.c_str(), format.encoding.c_str());
  std::printf("points:      %zu\n", cloud.size());
  std::string names;
  for (const auto& n : attribute_names(cloud)) names += (names.empty() ? "" : ", ") + n;
  std::printf("attributes:  %s\n", names.empty() ? "(none)" : names.c_str());
  const AxisAlignedBox box = bounding_box(cloud);
  if (!box.empty())
    std::printf("bounds:      min (%g, %g, %g)  max (%g, %g, %g)\n", box.min.x(), box.min.y(), box.min.z(), box.max.x(), box.max.y(),
                box.max.z());
  if (cloud.is_organized()) std::printf("organized:   %d x %d\n", cloud.width, cloud.height);
  std::printf("non-finite:  %zu\n", non_finite);
  if (format.is_mesh) std::printf("triangles:   %zu\n", triangles);
}

const RegisterCommand reg("info", [](CLI::App& app, CommonOptions& common) {
  auto opt = std::make_shared<InfoOptions>();
  auto* sub = app.add_subcommand("info", "Show what a point cloud or mesh file holds: format, encoding, point count, attributes, "
                                         "bounds, organized size, non-finite points and triangle count");
  sub->add_option("file", opt->file, "Cloud or mesh file (.ply .pcd .xyz .xyzn .xyzrgb .csv .pts .stl .obj)")->required();
  add_common_flags(*sub, common);
  sub->callback([opt, &common] { run_info(*opt, common); });
});

}  // namespace
}  // namespace rpk::cli
