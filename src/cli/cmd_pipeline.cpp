// run and reconstruct: photos or video to the sparse and dense model (and, for run, on through
// the align and scale stages of cmd_scale.cpp to the metric model).
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/pipeline/dense_stage.hpp"
#include "metricsfm/pipeline/sparse_stage.hpp"

namespace fs = std::filesystem;

namespace metricsfm::cli {
namespace {

// The flags of the sparse and dense stages, bound to the library's options.
struct ReconstructCommand {
  SparseOptions sparse;
  DenseOptions dense;
  std::string matcher = MatcherKindName(SparseOptions{}.matcher);
  std::string matching_backend = MatchingBackendName(SparseOptions{}.matching_backend);
  std::string mapper = MapperKindName(SparseOptions{}.mapper);
  std::string dense_backend = "auto";
  bool sparse_only = false;  // reconstruct --sparse-only

  // The options with the global ones applied; checks them all before any stage runs.
  void Resolve(const GlobalOptions& g) {
    if (sparse.images.empty() && sparse.video.empty()) throw Error(ErrorKind::kUsage, "give --images DIR or --video FILE");
    if (g.workspace.empty()) throw Error(ErrorKind::kUsage, "give --workspace DIR");
    g.Check();
    sparse.matcher = ParseMatcherKind(matcher);
    sparse.matching_backend = ParseMatchingBackend(matching_backend);
    sparse.mapper = ParseMapperKind(mapper);
    sparse.threads = dense.threads = g.threads;
    sparse.colmap = dense.colmap = g.colmap;
    sparse.verbose = dense.verbose = g.verbose;
    dense.force = sparse.force;
    dense.backend = ParseDenseBackend(dense_backend);
    sparse.Check();
    dense.Check();
    if (!sparse.images.empty() && !fs::is_directory(sparse.images))
      ThrowBadInput(sparse.images.string(), "", "not a folder of images");
    if (!sparse.video.empty() && !fs::is_regular_file(sparse.video))
      ThrowBadInput(sparse.video.string(), "", "no such video file");
  }
};

void AddInputFlags(CLI::App* cmd, ReconstructCommand& c) {
  SparseOptions& o = c.sparse;
  auto* images = cmd->add_option("--images", o.images, "Folder of photos (JPEG, PNG, TIFF, HEIC/HEIF)");
  auto* video = cmd->add_option("--video", o.video, "Video file (MP4, MOV, ...)");
  images->excludes(video);
  cmd->add_flag("--recursive", o.ingest.recursive, "Look for images in subfolders too");
  cmd->add_option("--max-keyframes", o.video_options.max_frames,
                  "Video: keep at most this many keyframes, thinned evenly over the video (3 to 1000000)")
      ->capture_default_str();
  cmd->add_flag("--force", o.force, "Redo stages whose outputs exist; replace a workspace of another scene");
  cmd->add_option("--matcher", c.matcher,
                  "Image pairs: auto (exhaustive up to 80 photos, retrieval beyond, sequential for a video), exhaustive, "
                  "sequential (ordered captures, loops closed by retrieval) or retrieval (each image with its most similar ones)")
      ->check(CLI::IsMember({"auto", "exhaustive", "sequential", "retrieval"}))
      ->capture_default_str();
  cmd->add_option("--retrieval-neighbours", o.retrieval.neighbours,
                  "Retrieval: each image is matched with this many most similar images (1 to 1000)")
      ->capture_default_str();
  cmd->add_option("--loop-neighbours", o.retrieval.loop_neighbours,
                  "Sequential pairs (a video): each image is also matched with this many most similar images outside "
                  "its sequential window, to close loops (0 to 1000; 0: sequential pairs only)")
      ->capture_default_str();
  cmd->add_option("--matching-backend", c.matching_backend, "ours (OpenCV FLANN + RANSAC) or colmap (its CPU matchers)")
      ->check(CLI::IsMember({"ours", "colmap"}))
      ->capture_default_str();
  cmd->add_option("--mapper", c.mapper,
                  "COLMAP's mapper: auto (incremental up to 1000 images, hierarchical beyond), incremental or "
                  "hierarchical (clusters of at most --mapper-leaf-images mapped side by side, then merged)")
      ->check(CLI::IsMember({"auto", "incremental", "hierarchical"}))
      ->capture_default_str();
  cmd->add_option("--mapper-leaf-images", o.leaf_images, "Hierarchical mapper: images in a cluster at most (10 or more)")
      ->capture_default_str();
  cmd->add_option("--mapper-global-ba-ratio", o.global_ba_ratio,
                  "Mapper: a global bundle adjustment each time the model grows by this factor (1 to 100; 0: "
                  "auto, COLMAP's 1.1 up to 100 images, 1.4 beyond)")
      ->capture_default_str();
  cmd->add_option("--mapper-min-pose-inliers", o.min_pose_inliers,
                  "Mapper: 2D-3D inliers an image needs to be registered (6 or more; COLMAP's own is 30)")
      ->capture_default_str();
  cmd->add_option("--max-features", o.features.max_features, "SIFT features per image (100 to 100000)")
      ->capture_default_str();
  cmd->add_flag("!--plain-sift", o.features.root_sift, "L2-normalised SIFT instead of RootSIFT");
  cmd->add_option("--sift-contrast", o.features.contrast_threshold,
                  "SIFT contrast threshold, 0.001 to 0.2 (lower finds more features on faint texture)")
      ->capture_default_str();
  cmd->add_option("--camera-model", o.camera_model,
                  "Known calibration: COLMAP camera model for every image (e.g. PINHOLE), with --camera-params");
  cmd->add_option("--camera-params", o.camera_params, "Its parameters in COLMAP's order, comma-separated (e.g. fx,fy,cx,cy)")
      ->delimiter(',');
  cmd->add_flag("--fix-intrinsics", o.fix_intrinsics, "The mapper keeps focal length and distortion as given");
  cmd->add_flag("--no-rematch-unregistered{false}", o.rematch_unregistered,
                "Map once (default: images the largest model lacks are matched with every other image and the mapping "
                "rerun when that links them)");
  cmd->add_option("--rematch-max-pairs", o.rematch_max_pairs,
                  "Skip that second pass when it would match more pairs than this (default 20000)");
  cmd->add_flag("--no-join-models{false}", o.join_models,
                "Keep the mapper's models apart (default: models sharing registered images with the largest are joined "
                "to it through those cameras and adjusted together)");
  cmd->add_option("--dense-backend", c.dense_backend, "Dense stereo: auto (COLMAP's on CUDA builds, else ours), cpu or colmap")
      ->check(CLI::IsMember({"auto", "cpu", "colmap"}))
      ->capture_default_str();
  cmd->add_option("--dense-max-images", c.dense.max_images,
                  "Dense: depth maps of at most this many registered images, spread over the cameras' poses (0: all)")
      ->capture_default_str();
}

void RunSparseAndDense(const ReconstructCommand& c, const GlobalOptions& g) {
  Workspace ws(g.workspace);
  const SparseSummary s = RunSparse(c.sparse, ws);
  std::string skipped;
  for (const auto& st : s.stages_skipped) skipped += (skipped.empty() ? "" : ", ") + st;
  if (s.video_frames > 0) std::printf("video: %zu keyframes of %d frames in %s\n", s.images, s.video_frames, ws.frames().c_str());
  std::printf("sparse: %zu of %zu images registered, %zu points, mean reprojection error %.3f px -> %s\n", s.registered,
              s.images, s.points, s.mean_reprojection_error, ws.sparse_model().c_str());
  if (!skipped.empty()) std::printf("resumed: %s already done (use --force to redo)\n", skipped.c_str());
  if (c.sparse_only) return;

  const DenseSummary d = RunDense(c.dense, ws);
  std::printf("dense: %zu fused points from %zu images (%s stereo, %.1f s) -> %s%s\n", d.fused_points, d.images,
              d.backend.c_str(), d.seconds, ws.fused_cloud().c_str(), d.skipped ? " (resumed)" : "");
}

}  // namespace

void AddRun(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("run", "Photos or video in, metric model out: reconstruct, align, segment, scale, measure");
  auto rc = std::make_shared<ReconstructCommand>();
  auto sc = std::make_shared<ScaleCommand>();
  auto mesh = std::make_shared<MeshOptions>();
  auto with_mesh = std::make_shared<bool>(false);
  AddInputFlags(cmd, *rc);
  AddScaleFlags(cmd, *sc);
  cmd->add_flag("--mesh", *with_mesh, "Also the surface mesh, WS/metric/mesh.ply (as metricsfm mesh)");
  AddMeshFlags(cmd, *mesh);
  cmd->callback([rc, sc, mesh, with_mesh, &g] {
    mesh->Check();
    rc->Resolve(g);
    sc->force = rc->sparse.force;
    sc->Resolve(g);
    const WorkspaceLease lease(g.workspace);
    RunSparseAndDense(*rc, g);
    RunAlignAndScale(*sc, g, true);
    Workspace ws(g.workspace);
    MeasureStageOptions measure;
    measure.force = rc->sparse.force;
    RunMeasureAndPrint(measure, ws);
    if (*with_mesh) {
      mesh->force = rc->sparse.force;
      RunMeshAndPrint(*mesh, g, ws);
    }
  });
}

void AddReconstruct(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("reconstruct", "Photos or video to a sparse and dense model of arbitrary scale");
  auto rc = std::make_shared<ReconstructCommand>();
  AddInputFlags(cmd, *rc);
  cmd->add_flag("--sparse-only", rc->sparse_only, "Stop after the sparse model (WS/sparse/0); dense can follow later");
  cmd->callback([rc, &g] {
    rc->Resolve(g);
    const WorkspaceLease lease(g.workspace);
    RunSparseAndDense(*rc, g);
  });
}

}  // namespace metricsfm::cli
