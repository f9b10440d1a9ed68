// The dense stage controller: undistort, depth maps (ours or COLMAP's), fuse; resumable, and
// built beside WS/dense so that a failure leaves an earlier result as it was.
#include "metricsfm/pipeline/dense_stage.hpp"

#include <sstream>

#include "metricsfm/error.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "metricsfm/stopwatch.hpp"
#include "metricsfm/temp_files.hpp"
#include "metricsfm/threads.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// The image folder the sparse stage used (WS/ingest.json "folder"; WS/frames for a video).
fs::path ImageFolder(const DenseOptions& opt, const Workspace& ws) {
  fs::path folder = opt.images.empty() ? ws.ImageFolder() : opt.images;
  if (folder.empty())
    ThrowBadInput(ws.ingest_list().string(), "", "missing: run the sparse stage first or name the image folder");
  if (!fs::is_directory(folder)) ThrowBadInput(folder.string(), "", "image folder of the sparse model not found");
  return fs::absolute(folder);
}

OptionList StageOptions(const DenseOptions& o, const fs::path& images, const std::string& backend) {
  OptionList l;
  l.Add("images", images).Add("backend", backend).Add("undistort_max_image_size", o.undistort_max_image_size);
  l.Add("colmap_max_image_size", o.colmap_max_image_size);
  // Unnamed at the default, so that results from before the option stand.
  if (o.max_images != DenseOptions{}.max_images) l.Add("max_images", o.max_images);
  l.Append("mvs", o.mvs.ToList()).Append("fusion", o.fusion.ToList());
  return l;
}

// A digest of the sparse model's bytes and of every option that changes the output.
std::string StageFingerprint(const Workspace& ws, const OptionList& options) {
  std::string s;
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin", "cameras.txt", "images.txt", "points3D.txt"}) {
    const std::string digest = FileFingerprint(ws.sparse_model() / f);
    if (!digest.empty()) s += std::string(f) + ":" + digest + "|";
  }
  return Fingerprint(s + options.Text());
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool UseColmapStereo(DenseBackend backend, const ColmapRunner& colmap) {
  switch (backend) {
    case DenseBackend::kAuto: return colmap.info().has_cuda;
    case DenseBackend::kCpu: return false;
    case DenseBackend::kColmap:
      if (!colmap.info().has_cuda)
        throw Error(ErrorKind::kExternalTool, "dense backend colmap: " + colmap.info().binary.string() +
                                                  " was built without CUDA, so patch_match_stereo cannot run; use "
                                                  "--dense-backend cpu (or auto)");
      return true;
  }
  return false;
}

// Undistort, stereo and fusion into `layout` (WS/dense.tmp).
void BuildDense(const DenseOptions& opt, const Workspace& ws, const fs::path& images, bool use_colmap,
                const ColmapRunner& colmap, const DenseLayout& layout, DenseSummary& summary) {
  ColmapRunOptions run_opts;
  run_opts.echo = opt.verbose;
  Stopwatch clock;
  // More images than the stage takes: undistort a model cut to the chosen ones.
  const Reconstruction model = ReadModel(ws.sparse_model());
  summary.model_images = model.images.size();
  const std::vector<std::uint32_t> views = SelectDenseViews(model, static_cast<std::size_t>(opt.max_images));
  fs::path input = ws.sparse_model();
  if (views.size() < model.images.size()) {
    input = ws.dense_views_tmp();
    fs::remove_all(input);
    fs::create_directories(input);
    WriteModel(SubsetModel(model, views), input, ModelFormat::kBinary);
  }
  std::vector<std::string> und = {"--image_path", images.string(), "--input_path", input.string(),
                                  "--output_path", layout.root.string(), "--output_type", "COLMAP"};
  if (opt.undistort_max_image_size > 0) {
    und.push_back("--max_image_size");
    und.push_back(std::to_string(opt.undistort_max_image_size));
  }
  colmap.Run("image_undistorter", "image_undistorter", und, run_opts);
  if (input != ws.sparse_model()) fs::remove_all(input);
  summary.undistort_seconds = clock.Seconds();
  summary.images = ReadModel(layout.sparse()).images.size();

  clock.Restart();
  if (use_colmap) {
    colmap.Run("patch_match_stereo", "patch_match_stereo",
               {"--workspace_path", layout.root.string(), "--workspace_format", "COLMAP",
                "--PatchMatchStereo.geom_consistency", "true", "--PatchMatchStereo.max_image_size",
                std::to_string(opt.colmap_max_image_size)},
               run_opts);
  } else {
    MvsOptions mvs = opt.mvs;
    if (mvs.threads <= 0) mvs.threads = EffectiveThreads(opt.threads);
    summary.mvs = ComputeDepthMaps(layout.root, mvs);
  }
  summary.stereo_seconds = clock.Seconds();

  clock.Restart();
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
  summary.fusion_seconds = clock.Seconds();
  summary.fused_points = fs::exists(layout.fused()) ? ReadPly(layout.fused()).size() : 0;
  if (summary.fused_points == 0)
    throw Error(ErrorKind::kReconstructionFailed,
                "dense: fusion of " + std::to_string(summary.images) +
                    " depth maps produced no points (too little texture or overlap; log: " +
                    (ws.log_dir() / "stereo_fusion.log").string() + ")");
}

}  // namespace

DenseBackend ParseDenseBackend(const std::string& name, const std::string& flag) {
  if (name == "auto") return DenseBackend::kAuto;
  if (name == "cpu") return DenseBackend::kCpu;
  if (name == "colmap") return DenseBackend::kColmap;
  throw Error(ErrorKind::kUsage, flag + " must be auto, cpu or colmap (got '" + name + "')");
}

void DenseOptions::Check() const {
  CheckRange("DenseOptions.undistort_max_image_size", undistort_max_image_size, 0, 100000);
  CheckRange("DenseOptions.colmap_max_image_size", colmap_max_image_size, 16, 100000);
  CheckRange("--dense-max-images", max_images, 0, 1000000);
  if (max_images > 0 && max_images < 3)
    throw Error(ErrorKind::kUsage, "--dense-max-images must be 0 (all images) or at least 3 (got " +
                                       std::to_string(max_images) + ")");
  mvs.Check();
  fusion.Check();
  CheckThreads("--threads", threads);
}

DenseSummary RunDense(const DenseOptions& opt, Workspace& ws) {
  opt.Check();
  const Stopwatch clock;
  DenseSummary summary;
  if (!HasModel(ws.sparse_model()))
    ThrowBadInput(ws.sparse_model().string(), "", "no sparse model: run `metricsfm reconstruct` first");
  const fs::path images = ImageFolder(opt, ws);
  const ColmapRunner colmap(ws.log_dir(), opt.colmap);
  const bool use_colmap = UseColmapStereo(opt.backend, colmap);
  summary.backend = use_colmap ? "colmap" : "cpu";

  const DenseLayout final_layout{ws.dense()};
  const OptionList options = StageOptions(opt, images, summary.backend);
  const std::string fp = StageFingerprint(ws, options);
  if (!opt.force && ws.StageDone("dense", fp) && fs::exists(final_layout.fused())) {
    summary.skipped = true;
    summary.fused_points = ReadPly(final_layout.fused()).size();
    summary.images = ReadModel(final_layout.sparse()).images.size();
    summary.model_images = ReadModel(ws.sparse_model()).images.size();
    summary.seconds = clock.Seconds();
    return summary;
  }
  ws.ClearStage("dense");

  const DenseLayout layout{ws.dense_tmp()};
  fs::remove_all(layout.root);
  TempFiles views_model({ws.dense_views_tmp()});  // gone on every way out
  try {
    BuildDense(opt, ws, images, use_colmap, colmap, layout, summary);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(layout.root, ec);
    throw;
  }
  // Replace the old result only now that the new one is complete.
  fs::remove_all(ws.dense());
  fs::rename(layout.root, ws.dense());
  summary.seconds = clock.Seconds();
  ws.RecordStage("dense", {{"seconds", summary.seconds},
                           {"images", double(summary.images)},
                           {"model_images", double(summary.model_images)},
                           {"fused_points", double(summary.fused_points)},
                           {"undistort_seconds", summary.undistort_seconds},
                           {"stereo_seconds", summary.stereo_seconds},
                           {"fusion_seconds", summary.fusion_seconds},
                           {"scene_planes", double(summary.mvs.scene_planes)},
                           {"plane_filled_pixels", double(summary.mvs.plane_filled)},
                           {"colmap_backend", use_colmap ? 1.0 : 0.0}},
                 options);
  ws.MarkStageDone("dense", fp);
  return summary;
}

}  // namespace metricsfm
