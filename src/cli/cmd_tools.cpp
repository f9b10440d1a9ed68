// convert and info: the io stage on its own, for users moving files between tools, and the colmap found.
#include <cctype>
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/eval.hpp"
#include "metricsfm/io.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"

namespace fs = std::filesystem;

namespace metricsfm::cli {
namespace {

PointCloud ModelPoints(const Reconstruction& model) {
  PointCloud cloud;
  ScalarField error{"reprojection_error", PlyType::kFloat32, {}};
  ScalarField track{"track_length", PlyType::kUInt32, {}};
  for (const auto& [id, p] : model.points3D) {
    cloud.positions.push_back(p.xyz.cast<float>());
    cloud.colors.push_back(p.rgb);
    error.values.push_back(p.error);
    track.values.push_back(static_cast<double>(p.track.size()));
  }
  cloud.fields = {std::move(error), std::move(track)};
  return cloud;
}

}  // namespace

void AddConvert(CLI::App& app, GlobalOptions&) {
  auto* cmd = app.add_subcommand("convert", "Convert COLMAP models (.bin <-> .txt, points to PLY) and point clouds (PLY, PCD, XYZ, LAS)");
  auto input = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("bin");
  auto ply_format = std::make_shared<std::string>("binary");
  cmd->add_option("--input,-i", *input, "Model folder or point cloud file")->required();
  cmd->add_option("--output,-o", *output, "Model folder, or .ply/.pcd/.xyz/.las file")->required();
  cmd->add_option("--format", *format, "Model format when writing a folder: bin or txt")
      ->check(CLI::IsMember({"bin", "txt"}))->capture_default_str();
  cmd->add_option("--ply", *ply_format, "PLY encoding: binary, ascii or big-endian")
      ->check(CLI::IsMember({"binary", "ascii", "big-endian"}))->capture_default_str();
  cmd->callback([=] {
    const fs::path in(*input), out(*output);
    const PlyFormat pf = *ply_format == "ascii" ? PlyFormat::kAscii
                         : *ply_format == "big-endian" ? PlyFormat::kBinaryBigEndian : PlyFormat::kBinaryLittleEndian;
    auto write_cloud = [&](const PointCloud& cloud) {
      if (out.extension() == ".ply") WritePly(cloud, out, pf);
      else WritePointCloud(cloud, out);
      std::printf("wrote %zu points to %s\n", cloud.size(), out.c_str());
    };
    if (fs::is_directory(in)) {
      const Reconstruction model = ReadModel(in);
      if (out.has_extension()) return write_cloud(ModelPoints(model));
      WriteModel(model, out, *format == "txt" ? ModelFormat::kText : ModelFormat::kBinary);
      std::printf("wrote %zu cameras, %zu images, %zu points to %s (%s)\n", model.cameras.size(), model.images.size(),
                  model.points3D.size(), out.c_str(), format->c_str());
      return;
    }
    std::string ext = in.extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    write_cloud(ext == ".las" ? ReadLas(in) : ReadPointCloud(in));
  });
}

void AddInfo(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("info", "Describe a COLMAP model, database or point cloud, or the colmap program found");
  auto model = std::make_shared<std::string>();
  auto database = std::make_shared<std::string>();
  auto cloud = std::make_shared<std::string>();
  cmd->add_option("--model", *model, "COLMAP model folder");
  cmd->add_option("--database", *database, "COLMAP database file");
  cmd->add_option("--cloud", *cloud, "Point cloud file");
  cmd->callback([=, &g] {
    if (!model->empty()) {
      const Reconstruction m = ReadModel(*model);
      std::size_t registered_obs = m.NumObservations();
      std::printf("cameras: %zu\nimages: %zu\npoints3D: %zu\nobservations: %zu\nmean track length: %.4f\n"
                  "mean reprojection error: %.4f px\n",
                  m.cameras.size(), m.images.size(), m.points3D.size(), registered_obs,
                  m.points3D.empty() ? 0.0 : static_cast<double>(registered_obs) / static_cast<double>(m.points3D.size()),
                  m.MeanReprojectionError());
      return;
    }
    if (!database->empty()) {
      if (!fs::is_regular_file(*database)) ThrowBadInput(*database, "", "no such database file");
      const Database db(*database);
      for (const char* t : {"cameras", "images", "keypoints", "descriptors", "matches", "two_view_geometries"})
        std::printf("%s: %zu\n", t, db.NumRows(t));
      return;
    }
    if (!cloud->empty()) {
      const PointCloud c = ReadPointCloud(*cloud);
      std::printf("points: %zu\nnormals: %s\ncolours: %s\n", c.size(), c.has_normals() ? "yes" : "no", c.has_colors() ? "yes" : "no");
      for (const auto& f : c.fields) std::printf("field: %s (%s)\n", f.name.c_str(), PlyTypeName(f.type));
      return;
    }
    const ColmapRunner runner(fs::path(), g.colmap);
    std::printf("colmap: %s\nversion: %s\ncuda: %s\n", runner.info().binary.c_str(), runner.info().version.c_str(),
                runner.info().has_cuda ? "yes" : "no");
  });
}

}  // namespace metricsfm::cli
