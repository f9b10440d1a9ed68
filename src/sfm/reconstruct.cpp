#include "metricsfm/sfm/reconstruct.hpp"

#include <chrono>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "metricsfm/error.hpp"
#include "metricsfm/io.hpp"
#include "metricsfm/sfm/colmap_runner.hpp"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace metricsfm {
namespace {

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int Threads(int requested) {
  return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// The image list is the scene's identity: a workspace made for other images is refused.
void CheckSameScene(const Workspace& ws, const IngestResult& in, const fs::path& folder, bool force) {
  if (force || !fs::exists(ws.ingest_list())) return;
  std::ifstream f(ws.ingest_list());
  ordered_json j;
  try {
    j = ordered_json::parse(f);
  } catch (const nlohmann::json::exception&) {
    ThrowBadInput(ws.ingest_list().string(), "", "not valid JSON; use --force to start the workspace again");
  }
  std::vector<std::string> before, now;
  for (const auto& im : j.value("images", ordered_json::array())) before.push_back(im.value("name", ""));
  for (const auto& im : in.images) now.push_back(im.name);
  if (before != now)
    ThrowBadInput(ws.root().string(), "",
                  "the workspace already holds another scene (" + std::to_string(before.size()) + " images from " +
                      j.value("folder", std::string("?")) + "); use a new workspace, or --force to replace it with " +
                      folder.string());
}

void WriteIngestList(const Workspace& ws, const IngestResult& in, const fs::path& folder) {
  ordered_json j;
  j["folder"] = fs::absolute(folder).string();
  j["images"] = ordered_json::array();
  for (const auto& im : in.images)
    j["images"].push_back({{"name", im.name}, {"width", im.width}, {"height", im.height}, {"camera", im.camera},
                           {"make", im.make}, {"model", im.model}, {"orientation", im.orientation},
                           {"focal_px", im.focal_px}, {"focal_from_exif", im.focal_from_exif}});
  j["cameras"] = ordered_json::array();
  for (const auto& c : in.cameras)
    j["cameras"].push_back({{"id", c.id}, {"make", c.make}, {"model", c.model}, {"width", c.camera.width},
                            {"height", c.camera.height}, {"focal_px", c.camera.params[0]}, {"prior", c.prior_focal_length}});
  j["warnings"] = in.warnings;
  WriteFileAtomically(ws.ingest_list(), [&](std::ofstream& out) { out << j.dump(2) << "\n"; }, false);
}

std::string IngestFingerprint(const IngestResult& in, const fs::path& folder) {
  std::string s = fs::absolute(folder).string();
  for (const auto& im : in.images) {
    std::error_code ec;
    const auto t = fs::last_write_time(im.path, ec).time_since_epoch().count();
    s += "|" + im.name + ":" + std::to_string(im.width) + "x" + std::to_string(im.height) + "@" + std::to_string(t);
  }
  return Fingerprint(s);
}

// Moves COLMAP's models from `tmp` into WS/sparse/0, 1, ... largest first.
std::pair<std::size_t, Reconstruction> AdoptModels(const fs::path& tmp, const Workspace& ws) {
  std::vector<std::pair<std::size_t, fs::path>> models;
  for (const auto& e : fs::directory_iterator(tmp))
    if (e.is_directory() && HasModel(e.path())) models.emplace_back(ReadModel(e.path()).images.size(), e.path());
  std::sort(models.begin(), models.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  if (models.empty()) return {0, {}};
  const fs::path staged = ws.root() / "sparse.new";
  fs::remove_all(staged);
  fs::create_directories(staged);
  for (std::size_t i = 0; i < models.size(); ++i) fs::rename(models[i].second, staged / std::to_string(i));
  // Replace the old sparse/ only now that the new one is complete.
  fs::remove_all(ws.sparse());
  fs::rename(staged, ws.sparse());
  fs::remove_all(tmp);
  return {models.size(), ReadModel(ws.sparse_model())};
}

// --camera-model / --camera-params: the same calibration for every camera. Throws kBadInput
// for an unknown model, a wrong number of parameters or parameters that do not fit the images.
void ApplyKnownCalibration(const ReconstructOptions& opt, IngestResult& in) {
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
    g.prior_focal_length = true;
  }
}

// Part of the features stage's fingerprint (the cameras go into the database there); empty when
// no calibration is given, so workspaces made before these options resume as they were.
std::string CalibrationKey(const ReconstructOptions& opt) {
  if (opt.camera_model.empty()) return "";
  std::ostringstream s;
  s.precision(17);
  s << "|camera:" << opt.camera_model;
  for (double p : opt.camera_params) s << "," << p;
  return s.str();
}

}  // namespace

ReconstructSummary ReconstructSparse(const ReconstructOptions& opt, Workspace& ws) {
  ReconstructSummary summary;
  const int threads = Threads(opt.threads);
  const ColmapRunner colmap(ws.log_dir(), opt.colmap);
  ColmapRunOptions run_opts;
  run_opts.echo = opt.verbose;

  // --- ingest ---
  auto t0 = std::chrono::steady_clock::now();
  fs::path images_dir = opt.images;
  if (!opt.video.empty()) {
    // Keyframes are the video's images; they are extracted again only when the video or the
    // options change.
    std::error_code ec;
    const auto mtime = fs::last_write_time(opt.video, ec).time_since_epoch().count();
    const VideoOptions& v = opt.video_options;
    const std::string fp_video = Fingerprint(fs::absolute(opt.video).string() + "@" + std::to_string(mtime) + "|" +
                                             std::to_string(v.min_motion) + "," + std::to_string(v.min_tracked) + "," +
                                             std::to_string(v.sharpness_window) + "," + std::to_string(v.max_frames));
    images_dir = ws.frames();
    if (opt.force || !ws.StageDone("video", fp_video) || !fs::is_directory(images_dir)) {
      ws.ClearStage("video");
      const VideoSummary vs = ExtractKeyframes(opt.video, images_dir, v);
      summary.video_frames = vs.frames_read;
      ws.RecordStage("video", {{"seconds", Since(t0)}, {"frames", static_cast<double>(vs.frames_read)},
                               {"keyframes", static_cast<double>(vs.keyframes)}, {"duration_s", vs.duration_s},
                               {"fps", vs.fps}});
      ws.MarkStageDone("video", fp_video);
      summary.stages_run.push_back("video");
    } else {
      summary.stages_skipped.push_back("video");
    }
    t0 = std::chrono::steady_clock::now();
  }
  IngestResult in = IngestImages(images_dir, opt.ingest);
  ApplyKnownCalibration(opt, in);
  CheckSameScene(ws, in, images_dir, opt.force);
  for (const auto& w : in.warnings) std::fprintf(stderr, "metricsfm: warning: %s\n", w.c_str());
  summary.images = in.images.size();
  summary.warnings = in.warnings;
  const std::string fp_ingest = IngestFingerprint(in, images_dir);
  const bool redo_all = opt.force || !ws.StageDone("ingest", fp_ingest);
  if (redo_all) {
    for (const char* s : {"ingest", "features", "matching", "mapping", "dense"}) ws.ClearStage(s);
    WriteIngestList(ws, in, images_dir);
    ws.RecordStage("ingest", {{"seconds", Since(t0)}, {"images", static_cast<double>(in.images.size())},
                              {"cameras", static_cast<double>(in.cameras.size())},
                              {"skipped", static_cast<double>(in.warnings.size())}});
    for (const auto& w : in.warnings) ws.AddWarning(w);
    ws.MarkStageDone("ingest", fp_ingest);
    summary.stages_run.push_back("ingest");
  } else {
    summary.stages_skipped.push_back("ingest");
  }

  // --- features ---
  const FeatureOptions& f = opt.features;
  const std::string fp_features = Fingerprint(fp_ingest + "|sift:" + std::to_string(f.max_features) + "," +
                                              std::to_string(f.max_image_size) + "," + std::to_string(f.root_sift) + "," +
                                              std::to_string(f.contrast_threshold) + CalibrationKey(opt));
  if (!ws.StageDone("features", fp_features)) {
    ws.ClearStage("matching");
    ws.ClearStage("mapping");
    t0 = std::chrono::steady_clock::now();
    // A fresh database: cameras and images as ingest found them, then the features.
    const fs::path tmp_db = ws.root() / "database.db.new";
    fs::remove(tmp_db);
    std::size_t keypoints = 0;
    {
      Database db(tmp_db);
      db.BeginTransaction();
      for (const auto& c : in.cameras) db.WriteCamera({c.camera, c.prior_focal_length});
      std::vector<FeatureJob> jobs;
      for (const auto& im : in.images) {
        DatabaseImage dbi;
        dbi.name = im.name;
        dbi.camera_id = im.camera;
        jobs.push_back({db.WriteImage(dbi), im.path});
      }
      db.Commit();
      FeatureOptions fo = f;
      fo.threads = threads;
      keypoints = ExtractFeatures(jobs, db, fo).keypoints;
    }
    fs::rename(tmp_db, ws.database());
    const double n = static_cast<double>(in.images.size());
    ws.RecordStage("features", {{"seconds", Since(t0)}, {"images", n}, {"keypoints", static_cast<double>(keypoints)},
                                {"keypoints_per_image", static_cast<double>(keypoints) / n}});
    ws.MarkStageDone("features", fp_features);
    summary.stages_run.push_back("features");
  } else {
    summary.stages_skipped.push_back("features");
  }

  // --- matching ---
  MatcherKind kind = opt.matcher;
  if (kind == MatcherKind::kAuto)  // a video is an ordered capture
    kind = opt.video.empty() && in.images.size() <= opt.exhaustive_limit ? MatcherKind::kExhaustive : MatcherKind::kSequential;
  const bool ours = opt.matching_backend == MatchingBackend::kOurs;
  const std::string fp_matching = Fingerprint(fp_features + "|match:" + std::to_string(static_cast<int>(kind)) + "," +
                                              std::to_string(opt.sequential_overlap) + (ours ? ",ours" : ",colmap"));
  if (!ws.StageDone("matching", fp_matching)) {
    ws.ClearStage("mapping");
    t0 = std::chrono::steady_clock::now();
    if (ours) {
      Database db(ws.database());
      db.ClearMatches();
      std::vector<std::uint32_t> ids;
      for (const auto& im : db.ReadImages()) ids.push_back(im.image_id);  // name order, as ingested
      const auto pairs = kind == MatcherKind::kExhaustive ? ExhaustivePairs(ids) : SequentialPairs(ids, opt.sequential_overlap, true);
      MatchOptions mo;
      mo.threads = threads;
      MatchAndVerify(db, pairs, mo);
    } else {
      {
        Database db(ws.database());
        db.ClearMatches();
      }
      const std::string db_path = ws.database().string();
      const std::string nt = std::to_string(threads);
      if (kind == MatcherKind::kExhaustive)
        colmap.Run("matching", "exhaustive_matcher",
                   {"--database_path", db_path, "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", nt}, run_opts);
      else
        colmap.Run("matching", "sequential_matcher",
                   {"--database_path", db_path, "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", nt,
                    "--SequentialMatching.overlap", std::to_string(opt.sequential_overlap),
                    "--SequentialMatching.quadratic_overlap", "1", "--SequentialMatching.loop_detection", "0"},
                   run_opts);
    }
    const Database db(ws.database());
    std::size_t verified = 0;
    for (const auto& [pair, rows] : db.TwoViewGeometryPairs()) verified += rows > 0;
    ws.RecordStage("matching", {{"seconds", Since(t0)}, {"pairs", static_cast<double>(db.NumRows("matches"))},
                                {"verified_pairs", static_cast<double>(verified)},
                                {"colmap_matcher", ours ? 0.0 : 1.0},
                                {"sequential", kind == MatcherKind::kSequential ? 1.0 : 0.0}});
    ws.MarkStageDone("matching", fp_matching);
    summary.stages_run.push_back("matching");
  } else {
    summary.stages_skipped.push_back("matching");
  }

  // --- mapping ---
  const std::string fp_mapping = Fingerprint(fp_matching + "|mapper" + (opt.fix_intrinsics ? "|fixed" : ""));
  Reconstruction model;
  if (!ws.StageDone("mapping", fp_mapping) || !HasModel(ws.sparse_model())) {
    ws.ClearStage("dense");
    t0 = std::chrono::steady_clock::now();
    const fs::path tmp = ws.root() / "sparse.tmp";
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    bool no_initial_pair = false;  // set from COLMAP's output
    ColmapRunOptions map_opts = run_opts;
    map_opts.on_line = [&](const std::string& line) {
      // COLMAP's last word when it could not build any model.
      no_initial_pair = no_initial_pair || line.find("failed to create sparse model") != std::string::npos;
    };
    try {
      colmap.Run("mapping", "mapper",
                 {"--database_path", ws.database().string(), "--image_path", fs::absolute(images_dir).string(),
                  "--output_path", tmp.string(), "--Mapper.num_threads", std::to_string(threads),
                  "--Mapper.ba_refine_focal_length", opt.fix_intrinsics ? "0" : "1",
                  "--Mapper.ba_refine_principal_point", "0",
                  "--Mapper.ba_refine_extra_params", opt.fix_intrinsics ? "0" : "1"},
                 map_opts);
    } catch (const Error& e) {
      // COLMAP exits with an error when it cannot start a model: that is the input's fault.
      if (e.kind() != ErrorKind::kExternalTool || !no_initial_pair) throw;
      throw Error(ErrorKind::kReconstructionFailed,
                  "0 of " + std::to_string(in.images.size()) +
                      " images registered: no image pair with enough matches to start from (too little overlap or "
                      "texture; log: " + (ws.log_dir() / "mapping.log").string() + ")");
    }
    auto [count, largest] = AdoptModels(tmp, ws);
    if (count == 0 || largest.images.size() < 3)
      throw Error(ErrorKind::kReconstructionFailed,
                  std::to_string(count == 0 ? 0 : largest.images.size()) + " of " + std::to_string(in.images.size()) +
                      " images registered: too little overlap or texture (log: " + (ws.log_dir() / "mapping.log").string() + ")");
    summary.models = count;
    model = std::move(largest);
    ws.RecordStage("mapping", {{"seconds", Since(t0)}, {"images", static_cast<double>(in.images.size())},
                               {"registered", static_cast<double>(model.images.size())},
                               {"models", static_cast<double>(count)},
                               {"points", static_cast<double>(model.points3D.size())},
                               {"mean_reprojection_error_px", model.MeanReprojectionError()}});
    if (model.images.size() < in.images.size()) {
      const std::string w = std::to_string(model.images.size()) + " of " + std::to_string(in.images.size()) +
                            " images registered in the largest model (" + std::to_string(count) + " models)";
      ws.AddWarning(w);
      summary.warnings.push_back(w);
    }
    ws.MarkStageDone("mapping", fp_mapping);
    summary.stages_run.push_back("mapping");
  } else {
    model = ReadModel(ws.sparse_model());
    summary.stages_skipped.push_back("mapping");
  }
  summary.registered = model.images.size();
  summary.points = model.points3D.size();
  summary.mean_reprojection_error = model.MeanReprojectionError();
  return summary;
}

}  // namespace metricsfm
