// run and reconstruct: photos or video to the sparse and dense model (and, for run, on to the
// metric model through the scale stages of cmd_scale.cpp).
#include <filesystem>

#include <cstdio>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/dense.hpp"
#include "metricsfm/sfm/reconstruct.hpp"

namespace fs = std::filesystem;

namespace metricsfm::cli {

namespace {

struct InputOptions {
  std::string images;
  std::string video;
  bool recursive = false;
  bool force = false;
  std::string matcher = "auto";
  std::string matching_backend = "ours";
  int max_features = 8192;
  double contrast = 0.02;
  bool plain_sift = false;
  std::string camera_model;
  std::vector<double> camera_params;
  bool fix_intrinsics = false;
};

void AddInputs(CLI::App* cmd, InputOptions& in) {
  auto* images = cmd->add_option("--images", in.images, "Folder of photos (JPEG, PNG, TIFF)");
  auto* video = cmd->add_option("--video", in.video, "Video file (MP4, MOV, ...)");
  images->excludes(video);
  cmd->add_flag("--recursive", in.recursive, "Look for images in subfolders too");
  cmd->add_flag("--force", in.force, "Redo stages whose outputs exist; replace a workspace of another scene");
  cmd->add_option("--matcher", in.matcher, "Image pairs: auto, exhaustive or sequential (ordered captures)")
      ->check(CLI::IsMember({"auto", "exhaustive", "sequential"}))
      ->capture_default_str();
  cmd->add_option("--matching-backend", in.matching_backend, "ours (OpenCV FLANN + RANSAC) or colmap (its CPU matchers)")
      ->check(CLI::IsMember({"ours", "colmap"}))
      ->capture_default_str();
  cmd->add_option("--max-features", in.max_features, "SIFT features per image")->check(CLI::Range(100, 100000))->capture_default_str();
  cmd->add_flag("--plain-sift", in.plain_sift, "L2-normalised SIFT instead of RootSIFT");
  cmd->add_option("--sift-contrast", in.contrast, "SIFT contrast threshold (lower finds more features on faint texture)")
      ->check(CLI::Range(0.001, 0.2))
      ->capture_default_str();
  cmd->add_option("--camera-model", in.camera_model,
                  "Known calibration: COLMAP camera model for every image (e.g. PINHOLE), with --camera-params");
  cmd->add_option("--camera-params", in.camera_params, "Its parameters in COLMAP's order, comma-separated (e.g. fx,fy,cx,cy)")
      ->delimiter(',');
  cmd->add_flag("--fix-intrinsics", in.fix_intrinsics, "The mapper keeps focal length and distortion as given");
}

// The sparse half of the reconstruction, shared by run and reconstruct; prints its summary.
void RunSparse(const InputOptions& in, const GlobalOptions& g) {
  ReconstructOptions opt;
  opt.images = in.images;
  opt.video = in.video;
  opt.ingest.recursive = in.recursive;
  opt.force = in.force;
  opt.matcher = in.matcher == "exhaustive" ? MatcherKind::kExhaustive
                : in.matcher == "sequential" ? MatcherKind::kSequential : MatcherKind::kAuto;
  opt.matching_backend = in.matching_backend == "colmap" ? MatchingBackend::kColmap : MatchingBackend::kOurs;
  opt.features.max_features = in.max_features;
  opt.features.root_sift = !in.plain_sift;
  opt.features.contrast_threshold = in.contrast;
  opt.camera_model = in.camera_model;
  opt.camera_params = in.camera_params;
  opt.fix_intrinsics = in.fix_intrinsics;
  opt.threads = g.threads;
  opt.colmap = g.colmap;
  opt.verbose = g.verbose;
  Workspace ws(g.workspace);
  const ReconstructSummary s = ReconstructSparse(opt, ws);
  std::string skipped;
  for (const auto& st : s.stages_skipped) skipped += (skipped.empty() ? "" : ", ") + st;
  if (s.video_frames > 0) std::printf("video: %zu keyframes of %d frames in %s\n", s.images, s.video_frames, ws.frames().c_str());
  std::printf("sparse: %zu of %zu images registered, %zu points, mean reprojection error %.3f px -> %s\n", s.registered,
              s.images, s.points, s.mean_reprojection_error, ws.sparse_model().c_str());
  if (!skipped.empty()) std::printf("resumed: %s already done (use --force to redo)\n", skipped.c_str());
}

void AddDenseBackend(CLI::App* cmd, std::string& backend) {
  cmd->add_option("--dense-backend", backend, "Dense stereo: auto (COLMAP's on CUDA builds, else ours), cpu or colmap")
      ->check(CLI::IsMember({"auto", "cpu", "colmap"}))
      ->capture_default_str();
}

DenseBackend ParseDenseBackend(const std::string& name) {
  return name == "cpu" ? DenseBackend::kCpu : name == "colmap" ? DenseBackend::kColmap : DenseBackend::kAuto;
}

// The dense half: WS/dense and WS/dense/fused.ply from the sparse model; prints its summary.
void RunDense(const InputOptions& in, const std::string& backend, const GlobalOptions& g) {
  DenseOptions opt;
  opt.backend = ParseDenseBackend(backend);
  opt.force = in.force;
  opt.threads = g.threads;
  opt.colmap = g.colmap;
  opt.verbose = g.verbose;
  Workspace ws(g.workspace);
  const DenseSummary d = ReconstructDense(opt, ws);
  std::printf("dense: %zu fused points from %zu images (%s stereo, %.1f s) -> %s%s\n", d.fused_points, d.images,
              d.backend.c_str(), d.seconds, (ws.dense() / "fused.ply").c_str(), d.skipped ? " (resumed)" : "");
}

void CheckInputs(const InputOptions& in, const GlobalOptions& g) {
  if (in.images.empty() && in.video.empty()) throw Error(ErrorKind::kUsage, "give --images DIR or --video FILE");
  if (g.workspace.empty()) throw Error(ErrorKind::kUsage, "give --workspace DIR");
  if (!in.images.empty() && !fs::is_directory(in.images))
    ThrowBadInput(in.images, "", "not a folder of images");
  if (!in.video.empty() && !fs::is_regular_file(in.video)) ThrowBadInput(in.video, "", "no such video file");
}


}  // namespace

void AddRun(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("run", "Photos or video in, metric model out: reconstruct, align, segment, scale");
  auto in = std::make_shared<InputOptions>();
  auto scale = std::make_shared<ScaleCommandOptions>();
  auto backend = std::make_shared<std::string>("auto");
  AddInputs(cmd, *in);
  AddDenseBackend(cmd, *backend);
  AddScaleOptions(cmd, *scale);
  cmd->callback([in, scale, backend, &g] {
    CheckInputs(*in, g);
    if (!scale->priors.empty() && !fs::is_regular_file(scale->priors)) ThrowBadInput(scale->priors, "", "no such priors file");
    RunSparse(*in, g);
    RunDense(*in, *backend, g);
    RunScaleStages(*scale, g);
  });
}

void AddReconstruct(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("reconstruct", "Photos or video to a sparse and dense model of arbitrary scale");
  auto in = std::make_shared<InputOptions>();
  auto backend = std::make_shared<std::string>("auto");
  AddInputs(cmd, *in);
  AddDenseBackend(cmd, *backend);
  cmd->callback([in, backend, &g] {
    CheckInputs(*in, g);
    RunSparse(*in, g);
    RunDense(*in, *backend, g);
  });
}

}  // namespace metricsfm::cli
