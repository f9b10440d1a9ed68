// The sparse stages: video keyframes, ingest, features, matching, mapping. Each step's
// fingerprint chains the previous one's, so a changed input or option reruns that step and
// every step after it; the others resume.
#include "metricsfm/pipeline/sparse_stage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "metricsfm/error.hpp"
#include "metricsfm/io/database.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/pipeline/artifacts.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "metricsfm/stopwatch.hpp"
#include "metricsfm/temp_files.hpp"
#include "metricsfm/threads.hpp"
#include "sparse_steps.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// Keyframes are the video's images; they are extracted again only when the video or the options
// change. Returns the folder the later steps read.
fs::path RunVideo(SparseRun& run) {
  const SparseOptions& opt = run.opt;
  if (opt.video.empty()) return opt.images;
  const Stopwatch clock;
  std::error_code ec;
  const auto mtime = fs::last_write_time(opt.video, ec).time_since_epoch().count();
  const OptionList options = opt.video_options.ToList();
  const std::string fp = Fingerprint(fs::absolute(opt.video).string() + "@" + std::to_string(mtime) + "|" + options.Text());
  const fs::path frames = run.ws.frames();
  if (!opt.force && run.ws.StageDone("video", fp) && fs::is_directory(frames)) {
    run.summary.stages_skipped.push_back("video");
    return frames;
  }
  run.ws.ClearStage("video");
  const VideoSummary vs = ExtractKeyframes(opt.video, frames, opt.video_options);
  run.summary.video_frames = vs.frames_read;
  run.ws.RecordStage("video", {{"seconds", clock.Seconds()}, {"frames", static_cast<double>(vs.frames_read)},
                               {"keyframes", static_cast<double>(vs.keyframes)}, {"duration_s", vs.duration_s},
                               {"fps", vs.fps}},
                     options);
  run.ws.MarkStageDone("video", fp);
  run.summary.stages_run.push_back("video");
  return frames;
}

// The image list is the scene's identity: a workspace made for other images is refused.
void CheckSameScene(const Workspace& ws, const IngestResult& in, const fs::path& folder, bool force) {
  if (force || !fs::exists(ws.ingest_list())) return;
  IngestList before;
  try {
    before = ReadIngestList(ws.ingest_list());
  } catch (const Error&) {
    ThrowBadInput(ws.ingest_list().string(), "", "not valid JSON; use --force to start the workspace again");
  }
  std::vector<std::string> now;
  for (const auto& im : in.images) now.push_back(im.name);
  if (before.image_names != now)
    ThrowBadInput(ws.root().string(), "",
                  "the workspace already holds another scene (" + std::to_string(before.image_names.size()) +
                      " images from " + before.folder.string() + "); use a new workspace, or --force to replace it with " +
                      folder.string());
}

std::string IngestFingerprint(const IngestResult& in, const fs::path& folder) {
  std::string s = fs::absolute(folder).string();
  for (const auto& im : in.images) {
    std::error_code ec;
    const auto t = fs::last_write_time(im.path, ec).time_since_epoch().count();
    // The safe name enters only where it differs, so workspaces from before safe names resume.
    s += "|" + im.name + (im.file == im.name ? "" : ">" + im.file) + ":" + std::to_string(im.width) + "x" + std::to_string(im.height) + "@" + std::to_string(t);
  }
  return Fingerprint(s);
}

// --camera-model / --camera-params: the same calibration for every camera. Throws kBadInput
// for an unknown model, a wrong number of parameters or parameters that do not fit the images.
void ApplyKnownCalibration(const SparseOptions& opt, IngestResult& in) {
  if (opt.camera_model.empty() && opt.camera_params.empty()) return;
  if (opt.camera_model.empty() || opt.camera_params.empty())
    ThrowBadInput("--camera-model / --camera-params", "", "give both the model and its parameters, or neither");
  const auto info = FindCameraModel(opt.camera_model);
  if (!info) {
    std::string names;
    for (const auto& m : CameraModels()) names += (names.empty() ? "" : ", ") + std::string(m.name);
    ThrowBadInput("--camera-model", "", "unknown camera model '" + opt.camera_model + "' (COLMAP's: " + names + ")");
  }
  if (static_cast<int>(opt.camera_params.size()) != info->num_params)
    ThrowBadInput("--camera-params", "", std::string(info->name) + " takes " + std::to_string(info->num_params) +
                                             " parameters (" + std::string(info->params) + "), got " +
                                             std::to_string(opt.camera_params.size()));
  for (auto& g : in.cameras) {
    g.camera.model = info->id;
    g.camera.params = opt.camera_params;
    const Eigen::Vector2d pp = g.camera.PrincipalPoint();
    if (!g.camera.ParamsValid() || !(g.camera.MeanFocalLength() > 0) || pp.x() <= 0 || pp.y() <= 0 ||
        pp.x() >= static_cast<double>(g.camera.width) || pp.y() >= static_cast<double>(g.camera.height))
      ThrowBadInput("--camera-params", "", "focal length or principal point does not fit the " +
                                               std::to_string(g.camera.width) + " x " + std::to_string(g.camera.height) +
                                               " images");
    // A focal length far outside the images' size is a typo (or 1e308), and COLMAP's mapper dies on it.
    const double size = static_cast<double>(std::max(g.camera.width, g.camera.height));
    const double f = g.camera.MeanFocalLength();
    if (!(f >= 0.1 * size && f <= 100 * size)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "focal length %.6g px is implausible for %d x %d images (expected %.6g to %.6g px)", f,
                    static_cast<int>(g.camera.width), static_cast<int>(g.camera.height), 0.1 * size, 100 * size);
      ThrowBadInput("--camera-params", "", buf);
    }
    g.prior_focal_length = true;
  }
}

bool ImagesStaged(const Workspace& ws, const IngestResult& in) {
  for (const auto& im : in.images)
    if (!fs::exists(ws.images() / im.file)) return false;
  return true;
}

// True when `path` is `folder` or lies under it (both canonical).
bool Within(const fs::path& path, const fs::path& folder) {
  return std::mismatch(folder.begin(), folder.end(), path.begin(), path.end()).first == folder.end();
}

// WS/image_links: every kept image under its safe name (a link, or a decoded copy of a HEIF file),
// built aside and renamed into place, so a killed run never leaves a partial folder that looks whole.
void StageImages(const SparseRun& run, const IngestResult& in, const fs::path& images_dir) {
  std::error_code ec;
  const fs::path user = fs::weakly_canonical(images_dir, ec);
  for (const fs::path& f : {run.ws.images(), run.ws.images_tmp()})
    if (Within(user, fs::weakly_canonical(f, ec)))
      ThrowBadInput(images_dir.string(), "", "is the workspace's own " + f.filename().string() + " folder: give the folder of your photos");
  const fs::path tmp = run.ws.images_tmp();
  TempFiles temp({tmp});
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  Progress progress("ingest: staging images", in.images.size());
  ParallelFor(in.images.size(), run.threads, [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t i = begin; i < end; ++i) {
      StageImage(in.images[i], tmp);
      progress.Advance();
    }
  }, 1);
  progress.Finish();
  fs::remove_all(run.ws.images());
  fs::rename(tmp, run.ws.images());
  temp.Commit();
}

// The images of the folder, validated against the workspace; WS/ingest.json when they changed.
std::string RunIngest(SparseRun& run, const fs::path& images_dir, IngestResult& in) {
  const Stopwatch clock;
  in = IngestImages(images_dir, run.opt.ingest);
  ApplyKnownCalibration(run.opt, in);
  CheckSameScene(run.ws, in, images_dir, run.opt.force);
  for (const auto& w : in.warnings) std::fprintf(stderr, "metricsfm: warning: %s\n", w.c_str());
  run.summary.images = in.images.size();
  run.summary.warnings = in.warnings;
  const std::string fp = IngestFingerprint(in, images_dir);
  if (!run.opt.force && run.ws.StageDone("ingest", fp)) {
    if (!ImagesStaged(run.ws, in)) {  // a workspace from before WS/image_links, or one whose folder was removed
      StageImages(run, in, images_dir);
      WriteIngestList(run.ws.ingest_list(), in, images_dir);
    }
    run.summary.stages_skipped.push_back("ingest");
    return fp;
  }
  run.ws.ClearStage("ingest");
  StageImages(run, in, images_dir);
  WriteIngestList(run.ws.ingest_list(), in, images_dir);
  run.ws.RecordStage("ingest", {{"seconds", clock.Seconds()}, {"images", static_cast<double>(in.images.size())},
                                {"cameras", static_cast<double>(in.cameras.size())},
                                {"skipped", static_cast<double>(in.warnings.size())}},
                     run.opt.ingest.ToList(), in.warnings);
  run.ws.MarkStageDone("ingest", fp);
  run.summary.stages_run.push_back("ingest");
  return fp;
}

// Part of the features stage's fingerprint (the cameras go into the database there); empty when
// no calibration is given.
std::string CalibrationKey(const SparseOptions& opt) {
  if (opt.camera_model.empty()) return "";
  std::ostringstream s;
  s.precision(17);
  s << "|camera:" << opt.camera_model;
  for (double p : opt.camera_params) s << "," << p;
  return s.str();
}

// A fresh database: cameras and images as ingest found them, then the features; it replaces
// WS/database.db only when complete.
std::string RunFeatures(SparseRun& run, const IngestResult& in, const std::string& fp_ingest) {
  const OptionList options = run.opt.features.ToList();
  const std::string fp = Fingerprint(fp_ingest + "|sift:" + options.Text() + CalibrationKey(run.opt));
  if (run.ws.StageDone("features", fp)) {
    run.summary.stages_skipped.push_back("features");
    return fp;
  }
  run.ws.ClearStage("features");
  const Stopwatch clock;
  const fs::path tmp_db = run.ws.database_tmp();
  TempFiles temp({tmp_db, tmp_db.string() + "-journal"});
  fs::remove(tmp_db);  // what a killed run left
  fs::remove(tmp_db.string() + "-journal");
  std::size_t keypoints = 0;
  {
    Database db(tmp_db);
    db.BeginTransaction();
    for (const auto& c : in.cameras) db.WriteCamera({c.camera, c.prior_focal_length});
    std::vector<FeatureJob> jobs;
    for (const auto& im : in.images) {
      DatabaseImage dbi;
      dbi.name = im.file;
      dbi.camera_id = im.camera;
      jobs.push_back({db.WriteImage(dbi), run.ws.images() / im.file});
    }
    db.Commit();
    FeatureOptions fo = run.opt.features;
    fo.threads = run.threads;
    keypoints = ExtractFeatures(jobs, db, fo).keypoints;
  }
  fs::rename(tmp_db, run.ws.database());
  temp.Commit();
  const double n = static_cast<double>(in.images.size());
  run.ws.RecordStage("features", {{"seconds", clock.Seconds()}, {"images", n}, {"keypoints", static_cast<double>(keypoints)},
                                  {"keypoints_per_image", static_cast<double>(keypoints) / n}},
                     options);
  run.ws.MarkStageDone("features", fp);
  run.summary.stages_run.push_back("features");
  return fp;
}

}  // namespace

void SparseOptions::Check() const {
  if (images.empty() == video.empty()) throw Error(ErrorKind::kUsage, "give --images DIR or --video FILE");
  ingest.Check();
  video_options.Check();
  features.Check();
  match.Check();
  retrieval.Check();
  CheckRange("SparseOptions.rematch_max_pairs", static_cast<double>(rematch_max_pairs), 0.0, 1e8);
  CheckRange("SparseOptions.sequential_overlap", sequential_overlap, 1, 100000);
  CheckRange("--mapper-leaf-images", leaf_images, 10, 1000000);
  CheckRange("--mapper-min-pose-inliers", min_pose_inliers, 6, 10000);
  if (global_ba_ratio != 0) CheckRange("--mapper-global-ba-ratio", global_ba_ratio, 1.0, 100.0);
  CheckThreads("--threads", threads);
  for (double p : camera_params)
    if (!std::isfinite(p)) throw Error(ErrorKind::kUsage, "--camera-params must be finite numbers");
}

SparseSummary RunSparse(const SparseOptions& opt, Workspace& ws) {
  opt.Check();
  SparseRun run{opt, ws, ColmapRunner(ws.log_dir(), opt.colmap), {}, EffectiveThreads(opt.threads), {}};
  run.run_opts.echo = opt.verbose;
  const fs::path images_dir = RunVideo(run);
  IngestResult in;
  const std::string fp_ingest = RunIngest(run, images_dir, in);
  const std::string fp_features = RunFeatures(run, in, fp_ingest);
  const std::string fp_matching = RunMatching(run, in, fp_features);
  const Reconstruction model = RunMapping(run, in, ws.images(), fp_matching);
  run.summary.registered = model.images.size();
  run.summary.points = model.points3D.size();
  run.summary.mean_reprojection_error = model.MeanReprojectionError();
  return run.summary;
}

}  // namespace metricsfm
