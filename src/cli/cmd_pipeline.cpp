// run, reconstruct, scale, evaluate: their interfaces as the issues define them. The stages
// behind them arrive one issue at a time; until then a command checks its inputs and says
// plainly which stages this build lacks (exit code 6, docs/cli.md).
#include <filesystem>

#include <cstdio>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/sfm/reconstruct.hpp"

namespace fs = std::filesystem;

namespace metricsfm::cli {

void StagesNotBuilt(const std::string& command, const std::string& stages) {
  throw Error(ErrorKind::kNotBuilt, "'metricsfm " + command + "' needs stages not built yet: " + stages +
                                        " (see docs/status.md)");
}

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

void CheckInputs(const InputOptions& in, const GlobalOptions& g) {
  if (in.images.empty() && in.video.empty()) throw Error(ErrorKind::kUsage, "give --images DIR or --video FILE");
  if (g.workspace.empty()) throw Error(ErrorKind::kUsage, "give --workspace DIR");
  if (!in.images.empty() && !fs::is_directory(in.images))
    ThrowBadInput(in.images, "", "not a folder of images");
  if (!in.video.empty() && !fs::is_regular_file(in.video)) ThrowBadInput(in.video, "", "no such video file");
}

constexpr const char* kReconstructStages = "dense (issue #4)";
constexpr const char* kScaleStages = "align, segment (issue #5), scale, refine (issue #6)";

}  // namespace

void AddRun(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("run", "Photos or video in, metric model out: reconstruct, align, segment, scale");
  auto in = std::make_shared<InputOptions>();
  auto region = std::make_shared<std::string>("EU");
  auto priors = std::make_shared<std::string>();
  AddInputs(cmd, *in);
  cmd->add_option("--region", *region, "Furniture standards region: US, EU, UK, Asia")->capture_default_str();
  cmd->add_option("--priors", *priors, "Furniture priors table (JSON) to use instead of the bundled one");
  cmd->callback([in, &g] {
    CheckInputs(*in, g);
    RunSparse(*in, g);
    StagesNotBuilt("run", std::string(kReconstructStages) + "; " + kScaleStages);
  });
}

void AddReconstruct(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("reconstruct", "Photos or video to a sparse and dense model of arbitrary scale");
  auto in = std::make_shared<InputOptions>();
  auto backend = std::make_shared<std::string>("auto");
  AddInputs(cmd, *in);
  cmd->add_option("--dense-backend", *backend, "Dense stereo: auto, cpu or colmap (CUDA builds)")
      ->check(CLI::IsMember({"auto", "cpu", "colmap"}))
      ->capture_default_str();
  cmd->callback([in, &g] {
    CheckInputs(*in, g);
    RunSparse(*in, g);
    StagesNotBuilt("reconstruct", kReconstructStages);
  });
}

void AddScale(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("scale", "Metric scale of a workspace, a COLMAP model or a point cloud");
  auto model = std::make_shared<std::string>();
  auto cloud = std::make_shared<std::string>();
  auto* m = cmd->add_option("--model", *model, "COLMAP model folder (cameras, images, points3D)");
  auto* c = cmd->add_option("--cloud", *cloud, "Point cloud (PLY, PCD, XYZ)");
  m->excludes(c);
  cmd->callback([model, cloud, &g] {
    if (model->empty() && cloud->empty() && g.workspace.empty())
      throw Error(ErrorKind::kUsage, "give --workspace DIR, --model DIR or --cloud FILE");
    if (!cloud->empty() && !fs::is_regular_file(*cloud)) ThrowBadInput(*cloud, "", "no such point cloud file");
    if (!model->empty() && !fs::is_directory(*model)) ThrowBadInput(*model, "", "no such model folder");
    StagesNotBuilt("scale", kScaleStages);
  });
}

void AddEvaluate(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("evaluate", "Score a metric model against a laser scan or reference poses");
  auto reference = std::make_shared<std::string>();
  auto poses = std::make_shared<std::string>();
  auto model = std::make_shared<std::string>();
  auto cloud = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("--reference", *reference, "Reference scan (PLY, PCD, XYZ, PTS, PTX, LAS)");
  cmd->add_option("--reference-poses", *poses, "Reference cameras: COLMAP model, TUM trajectory or truth.json");
  cmd->add_option("--model", *model, "COLMAP model to score instead of WS/metric");
  cmd->add_option("--cloud", *cloud, "Point cloud to score instead of WS/metric/fused.ply");
  cmd->add_option("--out", *out, "Output folder (default WS/eval)");
  cmd->callback([reference, poses, &g, model, cloud] {
    if (reference->empty() && poses->empty()) throw Error(ErrorKind::kUsage, "give --reference SCAN and/or --reference-poses FILE");
    if (g.workspace.empty() && model->empty() && cloud->empty())
      throw Error(ErrorKind::kUsage, "give --workspace DIR, --model DIR or --cloud FILE");
    if (!reference->empty() && !fs::exists(*reference)) ThrowBadInput(*reference, "", "no such reference file");
    StagesNotBuilt("evaluate", "eval, report (issue #7)");
  });
}

}  // namespace metricsfm::cli
