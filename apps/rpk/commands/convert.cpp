// rpk convert IN OUT: rewrite a point cloud or mesh in another format or encoding (by extension).
#include <cstdio>

#include "cli_arguments.hpp"
#include "command.hpp"
#include "json_output.hpp"
#include "rpk/core/error.hpp"
#include "rpk/io/mesh_io.hpp"
#include "rpk/io/point_cloud_io.hpp"

namespace rpk::cli {
namespace {

struct ConvertOptions {
  std::string input, output;
  std::string encoding = "binary";
};

void run_convert(const ConvertOptions& opt, const CommonOptions& common) {
  refuse_to_overwrite_input(opt.input, opt.output, "convert");
  const io::Encoding encoding = io::encoding_from_name(opt.encoding);
  const io::FileFormatInfo in = io::describe_file(opt.input);
  const bool out_is_mesh_format = io::is_mesh_extension(opt.output) && !io::is_point_cloud_extension(opt.output);
  std::size_t points = 0, triangles = 0;
  if (in.is_mesh && io::is_mesh_extension(opt.output)) {
    const TriangleMesh mesh = io::read_mesh(opt.input);
    io::WriteMeshSettings s;
    s.encoding = encoding;
    io::write_mesh(opt.output, mesh, s);
    points = mesh.vertices.size();
    triangles = mesh.triangles.size();
  } else {
    if (out_is_mesh_format)
      throw InvalidArgument("'" + opt.input + "' is a point cloud without triangles; it cannot be written as a mesh to '" + opt.output + "'");
    const PointCloud cloud = in.is_mesh && in.format != "PLY" ? vertices_as_cloud(io::read_mesh(opt.input)) : io::read_point_cloud(opt.input);
    io::WriteCloudSettings s;
    s.encoding = encoding;
    io::write_point_cloud(opt.output, cloud, s);
    points = cloud.size();
  }
  if (common.json) {
    print_json({{"input", opt.input}, {"output", opt.output}, {"points", points}, {"triangles", triangles}, {"encoding", opt.encoding}});
  } else if (!common.quiet) {
    std::printf("wrote %s: %zu points%s\n", opt.output.c_str(), points,
                triangles ? (", " + std::to_string(triangles) + " triangles").c_str() : "");
  }
}

const RegisterCommand reg("convert", [](CLI::App& app, CommonOptions& common) {
  auto opt = std::make_shared<ConvertOptions>();
  auto* sub = app.add_subcommand("convert", "Convert a point cloud or mesh to another format (chosen by the output extension). "
                                            "Meshes (.ply with faces, .stl, .obj) stay meshes when the output is a mesh format.");
  sub->add_option("input", opt->input, "Input file")->required();
  sub->add_option("output", opt->output, "Output file (never the input; written atomically)")->required();
  sub->add_option("--encoding", opt->encoding, "ascii, binary (little endian), binary_big_endian (PLY) or compressed (PCD)")
      ->check(CLI::IsMember({"ascii", "binary", "binary_little_endian", "binary_big_endian", "compressed", "binary_compressed"}))
      ->capture_default_str();
  add_common_flags(*sub, common);
  sub->callback([opt, &common] { run_convert(*opt, common); });
});

}  // namespace
}  // namespace rpk::cli
