// The dense stage controller: undistort, depth maps (ours or COLMAP's), fuse; resumable, and
// built beside WS/dense so that a failure leaves an earlier result as it was.
#include <chrono>
#include <sstream>
#include <thread>

#include "metricsfm/dense.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/sfm/colmap_runner.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The image folder the sparse stage used (WS/ingest.json "folder"; WS/frames for a video).
fs::path ImageFolder(const DenseOptions& opt, const Workspace& ws) {
  fs::path folder = opt.images.empty() ? ws.ImageFolder() : opt.images;
  if (folder.empty())
    ThrowBadInput(ws.ingest_list().string(), "", "missing: run the sparse stage first or name the image folder");
  if (!fs::is_directory(folder)) ThrowBadInput(folder.string(), "", "image folder of the sparse model not found");
  return fs::absolute(folder);
}

// A digest of the sparse model's bytes, the images folder and every option that changes output.
std::string StageFingerprint(const Workspace& ws, const fs::path& images, const std::string& backend,
                             const DenseOptions& o) {
  std::ostringstream s;
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin", "cameras.txt", "images.txt", "points3D.txt"}) {
    const fs::path p = ws.sparse_model() / f;
    if (fs::exists(p)) s << f << ":" << Fingerprint(ReadFileToString(p)) << "|";
  }
  const MvsOptions& m = o.mvs;
  const FusionOptions& fu = o.fusion;
  s << images.string() << "|" << backend << "|" << o.undistort_max_image_size << "," << o.colmap_max_image_size << "|"
    << m.max_image_size << "," << m.max_image_scale << "," << m.num_sources << "," << m.best_sources << "," << m.window_radius << ","
    << m.window_step << "," << m.iterations << "," << m.min_triangulation_angle_deg << "," << m.max_cost << ","
    << m.min_texture << "," << m.min_consistent << "," << m.max_reprojection_px << "," << m.max_relative_depth << ","
    << m.seed << "|" << m.plane_fill << "," << m.max_planes << "," << m.plane_min_share << "," << m.plane_fit_max_cost
    << "," << m.plane_inlier_distance << "," << m.plane_max_normal_deg << "," << m.plane_cell << "," << m.plane_close
    << "," << m.plane_ransac_iterations << "," << m.plane_manhattan_walls << "," << m.plane_max_incidence_deg << ","
    << m.plane_free_space << "," << m.plane_uniform_std << "," << m.plane_max_brightness_difference << ","
    << m.plane_min_ncc << "," << m.plane_min_views << "|" << fu.min_num_pixels << "," << fu.max_reproj_error << "," << fu.max_depth_error << ","
    << fu.max_normal_error;
  return Fingerprint(s.str());
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

DenseSummary ReconstructDense(const DenseOptions& opt, Workspace& ws) {
  const auto start = std::chrono::steady_clock::now();
  DenseSummary summary;
  if (!HasModel(ws.sparse_model()))
    ThrowBadInput(ws.sparse_model().string(), "", "no sparse model: run `metricsfm reconstruct` first");
  const fs::path images = ImageFolder(opt, ws);
  const ColmapRunner colmap(ws.log_dir(), opt.colmap);
  ColmapRunOptions run_opts;
  run_opts.echo = opt.verbose;

  bool use_colmap = false;
  switch (opt.backend) {
    case DenseBackend::kAuto: use_colmap = colmap.info().has_cuda; break;
    case DenseBackend::kCpu: use_colmap = false; break;
    case DenseBackend::kColmap:
      if (!colmap.info().has_cuda)
        throw Error(ErrorKind::kExternalTool, "dense backend colmap: " + colmap.info().binary.string() +
                                                  " was built without CUDA, so patch_match_stereo cannot run; use "
                                                  "--dense-backend cpu (or auto)");
      use_colmap = true;
      break;
  }
  summary.backend = use_colmap ? "colmap" : "cpu";
  const int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));

  const DenseLayout final_layout{ws.dense()};
  const std::string fp = StageFingerprint(ws, images, summary.backend, opt);
  if (!opt.force && ws.StageDone("dense", fp) && fs::exists(final_layout.fused())) {
    summary.skipped = true;
    summary.fused_points = ReadPly(final_layout.fused()).size();
    summary.images = ReadModel(final_layout.sparse()).images.size();
    summary.seconds = Since(start);
    return summary;
  }
  ws.ClearStage("dense");

  const DenseLayout layout{ws.root() / "dense.tmp"};
  fs::remove_all(layout.root);
  try {
    auto t0 = std::chrono::steady_clock::now();
    std::vector<std::string> und = {"--image_path", images.string(), "--input_path", ws.sparse_model().string(),
                                    "--output_path", layout.root.string(), "--output_type", "COLMAP"};
    if (opt.undistort_max_image_size > 0) {
      und.push_back("--max_image_size");
      und.push_back(std::to_string(opt.undistort_max_image_size));
    }
    colmap.Run("image_undistorter", "image_undistorter", und, run_opts);
    summary.undistort_seconds = Since(t0);
    summary.images = ReadModel(layout.sparse()).images.size();

    t0 = std::chrono::steady_clock::now();
    if (use_colmap) {
      colmap.Run("patch_match_stereo", "patch_match_stereo",
                 {"--workspace_path", layout.root.string(), "--workspace_format", "COLMAP",
                  "--PatchMatchStereo.geom_consistency", "true", "--PatchMatchStereo.max_image_size",
                  std::to_string(opt.colmap_max_image_size)},
                 run_opts);
    } else {
      MvsOptions mvs = opt.mvs;
      if (mvs.threads <= 0) mvs.threads = threads;
      summary.mvs = ComputeDepthMaps(layout.root, mvs);
    }
    summary.stereo_seconds = Since(t0);

    t0 = std::chrono::steady_clock::now();
    const FusionOptions& fu = opt.fusion;
    // One fusion thread: with several, the order in which pixels join clusters depends on the
    // scheduling, so the same depth maps fuse to a slightly different cloud on every run and the
    // stages after it (floor, segments, scale) cannot be reproduced.
    colmap.Run("stereo_fusion", "stereo_fusion",
               {"--workspace_path", layout.root.string(), "--workspace_format", "COLMAP", "--input_type", "geometric",
                "--output_path", layout.fused().string(), "--StereoFusion.num_threads", "1",
                "--StereoFusion.min_num_pixels", std::to_string(fu.min_num_pixels),
                "--StereoFusion.max_reproj_error", Num(fu.max_reproj_error),
                "--StereoFusion.max_depth_error", Num(fu.max_depth_error),
                "--StereoFusion.max_normal_error", Num(fu.max_normal_error)},
               run_opts);
    summary.fusion_seconds = Since(t0);
    const PointCloud fused = fs::exists(layout.fused()) ? ReadPly(layout.fused()) : PointCloud{};
    summary.fused_points = fused.size();
    if (fused.empty())
      throw Error(ErrorKind::kReconstructionFailed,
                  "dense: fusion of " + std::to_string(summary.images) +
                      " depth maps produced no points (too little texture or overlap; log: " +
                      (ws.log_dir() / "stereo_fusion.log").string() + ")");
  } catch (...) {
    std::error_code ec;
    fs::remove_all(layout.root, ec);
    throw;
  }
  // Replace the old result only now that the new one is complete.
  fs::remove_all(ws.dense());
  fs::rename(layout.root, ws.dense());
  summary.seconds = Since(start);
  ws.RecordStage("dense", {{"seconds", summary.seconds},
                           {"images", double(summary.images)},
                           {"fused_points", double(summary.fused_points)},
                           {"undistort_seconds", summary.undistort_seconds},
                           {"stereo_seconds", summary.stereo_seconds},
                           {"fusion_seconds", summary.fusion_seconds},
                           {"scene_planes", double(summary.mvs.scene_planes)},
                           {"plane_filled_pixels", double(summary.mvs.plane_filled)},
                           {"colmap_backend", use_colmap ? 1.0 : 0.0}});
  ws.MarkStageDone("dense", fp);
  return summary;
}

}  // namespace metricsfm
