// The sparse stage's matching and mapping steps, and the names of their options.
#include <algorithm>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "metricsfm/error.hpp"
#include "metricsfm/io/database.hpp"
#include "metricsfm/pipeline/artifacts.hpp"
#include "metricsfm/sfm/retrieval.hpp"
#include "metricsfm/stopwatch.hpp"
#include "metricsfm/temp_files.hpp"
#include "sparse_steps.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

constexpr double kColmapGlobalBaRatio = 1.1;  // COLMAP's default step between global adjustments
constexpr int kColmapMinPoseInliers = 30;    // COLMAP's Mapper.abs_pose_min_num_inliers
constexpr double kWideGlobalBaRatio = 1.4;    // its video preset's

void MatchWithColmap(SparseRun& run, MatcherKind kind) {
  {
    Database db(run.ws.database());
    db.ClearMatches();
  }
  const std::string db_path = run.ws.database().string();
  const std::string nt = std::to_string(run.threads);
  if (kind == MatcherKind::kExhaustive)
    run.colmap.Run("matching", "exhaustive_matcher",
                   {"--database_path", db_path, "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", nt},
                   run.run_opts);
  else
    run.colmap.Run("matching", "sequential_matcher",
                   {"--database_path", db_path, "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", nt,
                    "--SequentialMatching.overlap", std::to_string(run.opt.sequential_overlap),
                    "--SequentialMatching.quadratic_overlap", "1", "--SequentialMatching.loop_detection", "0"},
                   run.run_opts);
}

void MatchWithOurs(SparseRun& run, MatcherKind kind) {
  Database db(run.ws.database());
  db.ClearMatches();
  std::vector<std::uint32_t> ids;
  for (const auto& im : db.ReadImages()) ids.push_back(im.image_id);  // name order, as ingested
  const auto pairs = kind == MatcherKind::kExhaustive ? ExhaustivePairs(ids)
                                                      : SequentialPairs(ids, run.opt.sequential_overlap, true);
  MatchOptions mo = run.opt.match;
  mo.threads = run.threads;
  MatchAndVerify(db, pairs, mo);
}

}  // namespace

std::size_t DistinctModels(const std::vector<std::set<std::uint32_t>>& image_ids) {
  if (image_ids.empty()) return 0;
  const std::set<std::uint32_t>& largest = image_ids.front();
  return 1 + std::count_if(image_ids.begin() + 1, image_ids.end(), [&](const std::set<std::uint32_t>& m) {
           return !std::includes(largest.begin(), largest.end(), m.begin(), m.end());
         });
}

// Moves COLMAP's models from WS/sparse.tmp into WS/sparse/0, 1, ... largest first; the count is
// DistinctModels'.
std::pair<std::size_t, Reconstruction> AdoptModels(const Workspace& ws) {
  const fs::path tmp = ws.sparse_tmp();
  struct Found {
    fs::path dir;
    std::set<std::uint32_t> ids;
  };
  std::vector<Found> found;
  Reconstruction largest;  // each model is read once; the largest is kept for the caller
  for (const auto& e : fs::directory_iterator(tmp))
    if (e.is_directory() && HasModel(e.path())) {
      Reconstruction model = ReadModel(e.path());
      Found f{e.path(), {}};
      for (const auto& [id, image] : model.images) f.ids.insert(id);
      if (found.empty() || model.images.size() > largest.images.size()) largest = std::move(model);
      found.push_back(std::move(f));
    }
  if (found.empty()) return {0, {}};
  std::stable_sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.ids.size() > b.ids.size(); });
  std::vector<std::set<std::uint32_t>> ids;
  for (Found& f : found) ids.push_back(std::move(f.ids));
  const fs::path staged = ws.sparse_staged();
  fs::remove_all(staged);
  fs::create_directories(staged);
  for (std::size_t i = 0; i < found.size(); ++i) fs::rename(found[i].dir, staged / std::to_string(i));
  // Replace the old sparse/ only now that the new one is complete.
  fs::remove_all(ws.sparse());
  fs::rename(staged, ws.sparse());
  fs::remove_all(tmp);
  return {DistinctModels(ids), std::move(largest)};
}

namespace {

// `colmap mapper` (or `hierarchical_mapper`) into WS/sparse.tmp; COLMAP's failure to start a
// model is the input's fault.
void RunColmapMapper(SparseRun& run, std::size_t images, const fs::path& images_dir, MapperKind kind) {
  const fs::path tmp = run.ws.sparse_tmp();
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  bool no_initial_pair = false;
  ColmapRunOptions map_opts = run.run_opts;
  map_opts.on_line = [&](const std::string& line) {
    no_initial_pair = no_initial_pair || line.find("failed to create sparse model") != std::string::npos;
  };
  const bool fixed = run.opt.fix_intrinsics;
  const std::string threads = std::to_string(run.threads);
  std::vector<std::string> args = {"--database_path", run.ws.database().string(), "--image_path",
                                   fs::absolute(images_dir).string(), "--output_path", tmp.string(),
                                   "--Mapper.ba_refine_focal_length", fixed ? "0" : "1",
                                   "--Mapper.ba_refine_principal_point", "0",
                                   "--Mapper.ba_refine_extra_params", fixed ? "0" : "1"};
  std::ostringstream ratio_text;
  ratio_text.imbue(std::locale::classic());
  ratio_text << ResolveGlobalBaRatio(run.opt, images);
  const std::string ratio = ratio_text.str();
  args.insert(args.end(), {"--Mapper.ba_global_images_ratio", ratio, "--Mapper.ba_global_points_ratio", ratio,
                           "--Mapper.abs_pose_min_num_inliers", std::to_string(run.opt.min_pose_inliers)});
  if (kind == MapperKind::kHierarchical)
    // One thread a cluster: the clusters run side by side, as many as there are threads.
    args.insert(args.end(), {"--num_workers", threads, "--leaf_max_num_images", std::to_string(run.opt.leaf_images),
                             "--Mapper.num_threads", "1"});
  else
    args.insert(args.end(), {"--Mapper.num_threads", threads});
  try {
    run.colmap.Run("mapping", kind == MapperKind::kHierarchical ? "hierarchical_mapper" : "mapper", args, map_opts);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kExternalTool || !no_initial_pair) throw;
    throw Error(ErrorKind::kReconstructionFailed,
                "0 of " + std::to_string(images) +
                    " images registered: no image pair with enough matches to start from (too little overlap or "
                    "texture; log: " + (run.ws.log_dir() / "mapping.log").string() + ")");
  }
}

struct RematchFigures {
  std::size_t pairs = 0, verified = 0;
  std::size_t registered_before = 0;  // in the largest model of the first mapping
  bool over_budget = false, remapped = false, kept = false;
};

std::size_t VerifiedCount(const Database& db) {
  std::size_t n = 0;
  for (const auto& [pair, rows] : db.TwoViewGeometryPairs()) n += rows > 0;
  return n;
}

// COLMAP's matcher on a list of pairs (`matches_importer`), for --matching-backend colmap.
void MatchPairsWithColmap(SparseRun& run, const Database& db, const ImagePairs& pairs) {
  std::map<std::uint32_t, std::string> name;
  for (const auto& im : db.ReadImages()) name[im.image_id] = im.name;
  const fs::path list = run.ws.rematch_pairs();
  TempFiles temp({list});
  {
    std::ofstream out(list);
    for (const auto& [a, b] : pairs) out << name.at(a) << ' ' << name.at(b) << '\n';
    if (!out) throw Error(ErrorKind::kInternal, "cannot write " + list.string());
  }
  run.colmap.Run("rematch_matching", "matches_importer",
                 {"--database_path", run.ws.database().string(), "--match_list_path", list.string(), "--match_type",
                  "pairs", "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", std::to_string(run.threads)},
                 run.run_opts);
}

// The pairs of images outside the largest model that no pairing tried, matched and verified by the
// pairing's own backend; how many there were and how many verified.
void MatchUnregistered(SparseRun& run, const Reconstruction& model, RematchFigures& fig) {
  Database db(run.ws.database());
  std::vector<std::uint32_t> ids;
  for (const auto& im : db.ReadImages()) ids.push_back(im.image_id);
  std::set<std::uint32_t> registered;
  for (const auto& [id, im] : model.images) registered.insert(id);
  ImagePairs matched;
  for (const auto& [pair_id, rows] : db.MatchPairs()) matched.push_back(PairIdToImagePair(pair_id));
  const std::optional<ImagePairs> found = UnregisteredPairs(ids, registered, matched, run.opt.rematch_max_pairs);
  fig.over_budget = !found;
  if (!found || found->empty()) return;
  const ImagePairs& pairs = *found;
  const std::size_t before = VerifiedCount(db);
  if (run.opt.matching_backend == MatchingBackend::kColmap) {
    MatchPairsWithColmap(run, db, pairs);
  } else {
    MatchOptions mo = run.opt.match;
    mo.threads = run.threads;
    MatchAndVerify(db, pairs, mo);
  }
  fig.pairs = pairs.size();
  fig.verified = VerifiedCount(db) - before;
}

// Images the first mapping left out of the largest model (a room seen from the next only through
// its doorway, whose few pairs retrieval chose did not carry enough points across) get every pair
// no pairing tried; when any verifies the mapping runs again, and its models replace the first
// ones only when the largest holds more images.
RematchFigures RematchUnregistered(SparseRun& run, std::size_t images, const fs::path& images_dir, MapperKind kind,
                                   std::size_t& count, Reconstruction& model) {
  RematchFigures fig;
  fig.registered_before = model.images.size();
  if (!run.opt.rematch_unregistered || model.images.size() >= images) return fig;
  MatchUnregistered(run, model, fig);
  if (fig.verified == 0) return fig;
  const fs::path previous = run.ws.sparse_previous();
  fs::remove_all(previous);
  fs::rename(run.ws.sparse(), previous);
  const auto restore = [&] {
    fs::remove_all(run.ws.sparse());
    fs::rename(previous, run.ws.sparse());
  };
  std::pair<std::size_t, Reconstruction> second;
  // The second mapping logs as WS/log/mapping.log; the first one's log stays beside it.
  std::error_code ec;
  fs::rename(run.ws.log_dir() / "mapping.log", run.ws.log_dir() / "mapping_first.log", ec);
  try {
    RunColmapMapper(run, images, images_dir, kind);
    second = AdoptModels(run.ws);
  } catch (...) {  // the workspace keeps the first mapping's models
    restore();
    throw;
  }
  fig.remapped = true;
  if (second.second.images.size() <= model.images.size()) {
    restore();
    return fig;
  }
  fs::remove_all(previous);
  fig.kept = true;
  count = second.first;
  model = std::move(second.second);
  return fig;
}

// WS/sparse_models.json from the models now in WS/sparse (`largest` is sparse/0, already read),
// in the user's names.
void WriteModelsList(const Workspace& ws, const IngestResult& in, const Reconstruction& largest) {
  std::map<std::string, std::string> user;  // safe name (COLMAP's) -> the user's
  for (const auto& im : in.images) user[im.file] = im.name;
  SparseModelsList list;
  std::set<std::string> placed;
  const auto add = [&](const Reconstruction& m) {
    std::vector<std::string> names;
    for (const auto& [id, im] : m.images) {
      const auto it = user.find(im.name);
      names.push_back(it == user.end() ? im.name : it->second);
      placed.insert(im.name);
    }
    list.models.push_back(std::move(names));
  };
  add(largest);
  for (int i = 1; HasModel(ws.sparse() / std::to_string(i)); ++i) add(ReadModel(ws.sparse() / std::to_string(i)));
  for (const auto& im : in.images)
    if (!placed.count(im.file)) list.unregistered.push_back(im.name);
  WriteSparseModelsList(ws.sparse_models_list(), list);
}

}  // namespace

MatcherKind ParseMatcherKind(const std::string& name, const std::string& flag) {
  if (name == "auto") return MatcherKind::kAuto;
  if (name == "exhaustive") return MatcherKind::kExhaustive;
  if (name == "sequential") return MatcherKind::kSequential;
  if (name == "retrieval") return MatcherKind::kRetrieval;
  throw Error(ErrorKind::kUsage, flag + " must be auto, exhaustive, sequential or retrieval (got '" + name + "')");
}

MatchingBackend ParseMatchingBackend(const std::string& name, const std::string& flag) {
  if (name == "ours") return MatchingBackend::kOurs;
  if (name == "colmap") return MatchingBackend::kColmap;
  throw Error(ErrorKind::kUsage, flag + " must be ours or colmap (got '" + name + "')");
}

const char* MatcherKindName(MatcherKind kind) {
  switch (kind) {
    case MatcherKind::kExhaustive: return "exhaustive";
    case MatcherKind::kSequential: return "sequential";
    case MatcherKind::kRetrieval: return "retrieval";
    case MatcherKind::kAuto: break;
  }
  return "auto";
}

MapperKind ParseMapperKind(const std::string& name, const std::string& flag) {
  if (name == "auto") return MapperKind::kAuto;
  if (name == "incremental") return MapperKind::kIncremental;
  if (name == "hierarchical") return MapperKind::kHierarchical;
  throw Error(ErrorKind::kUsage, flag + " must be auto, incremental or hierarchical (got '" + name + "')");
}

const char* MapperKindName(MapperKind kind) {
  switch (kind) {
    case MapperKind::kIncremental: return "incremental";
    case MapperKind::kHierarchical: return "hierarchical";
    case MapperKind::kAuto: break;
  }
  return "auto";
}

const char* MatchingBackendName(MatchingBackend backend) { return backend == MatchingBackend::kColmap ? "colmap" : "ours"; }

// What `auto` means for this input: every pair of a small collection, a video's order, and
// retrieval for a large collection of photos, whose file order says nothing.
MatcherKind ResolveMatcher(const SparseOptions& opt, std::size_t images) {
  if (opt.matcher != MatcherKind::kAuto) return opt.matcher;
  if (!opt.video.empty()) return MatcherKind::kSequential;
  return images <= opt.exhaustive_limit ? MatcherKind::kExhaustive : MatcherKind::kRetrieval;
}

// What `auto` means: COLMAP's own step between global adjustments up to the limit, its video
// preset's beyond, where they are most of the mapping.
double ResolveGlobalBaRatio(const SparseOptions& opt, std::size_t images) {
  if (opt.global_ba_ratio != 0) return opt.global_ba_ratio;
  return images <= opt.wide_global_ba_above ? kColmapGlobalBaRatio : kWideGlobalBaRatio;
}

// What `auto` means: COLMAP's incremental mapper up to the limit; beyond it the hierarchical one,
// whose clusters map side by side and whose bundle adjustments stay the size of a leaf.
MapperKind ResolveMapper(const SparseOptions& opt, std::size_t images) {
  if (opt.mapper != MapperKind::kAuto) return opt.mapper;
  return images <= opt.hierarchical_limit ? MapperKind::kIncremental : MapperKind::kHierarchical;
}

std::string RunMatching(SparseRun& run, const IngestResult& in, const std::string& fp_features) {
  const SparseOptions& opt = run.opt;
  const MatcherKind kind = ResolveMatcher(opt, in.images.size());
  const bool ours = opt.matching_backend == MatchingBackend::kOurs;
  OptionList options;
  options.Add("matcher", MatcherKindName(kind)).Add("backend", MatchingBackendName(opt.matching_backend));
  options.Add("sequential_overlap", opt.sequential_overlap).Append("match", opt.match.ToList());
  // Sequential pairs close loops by retrieval unless --loop-neighbours 0.
  const bool loops = kind == MatcherKind::kSequential && opt.retrieval.loop_neighbours > 0;
  if (kind == MatcherKind::kRetrieval || loops) options.Append("retrieval", opt.retrieval.ToList());
  if (loops) options.Add("loop_neighbours", opt.retrieval.loop_neighbours);
  const std::string fp = Fingerprint(fp_features + "|match:" + options.Text());
  if (run.ws.StageDone("matching", fp)) {
    run.summary.stages_skipped.push_back("matching");
    return fp;
  }
  run.ws.ClearStage("matching");
  const Stopwatch clock;
  const bool our_vocabulary = (kind == MatcherKind::kRetrieval || loops) && ours;
  RetrievalFigures retrieval;
  if (our_vocabulary) retrieval = MatchWithRetrieval(run, in, fp_features, kind);
  else if (kind == MatcherKind::kRetrieval) MatchWithColmapVocabTree(run);
  else if (loops) MatchWithColmapVocabTree(run, opt.retrieval.loop_neighbours);
  else if (ours) MatchWithOurs(run, kind);
  else MatchWithColmap(run, kind);
  const Database db(run.ws.database());
  const std::size_t verified = VerifiedCount(db);
  std::vector<std::pair<std::string, double>> figures = {
      {"seconds", clock.Seconds()}, {"pairs", static_cast<double>(db.NumRows("matches"))},
      {"verified_pairs", static_cast<double>(verified)}, {"colmap_matcher", ours ? 0.0 : 1.0},
      {"sequential", kind == MatcherKind::kSequential ? 1.0 : 0.0}, {"retrieval", kind == MatcherKind::kRetrieval ? 1.0 : 0.0}};
  if (our_vocabulary) {
    if (loops)  // sequential pairs: the retrieval pairs are the loop pairs
      figures.insert(figures.end(), {{"loop_pairs", static_cast<double>(retrieval.retrieval_pairs)},
                                     {"loop_verified_pairs", static_cast<double>(retrieval.loop_verified_pairs)}});
    figures.insert(figures.end(), {{"vocabulary_words", static_cast<double>(retrieval.words)},
                                   {"vocabulary_cached", retrieval.vocabulary_cached ? 1.0 : 0.0},
                                   {"vocabulary_seconds", retrieval.vocabulary_seconds},
                                   {"retrieval_seconds", retrieval.retrieval_seconds},
                                   {"capture_pairs", static_cast<double>(retrieval.capture_pairs)},
                                   {"retrieval_pairs", static_cast<double>(retrieval.retrieval_pairs)},
                                   {"bridge_pairs", static_cast<double>(retrieval.bridge_pairs)},
                                   {"pieces", static_cast<double>(retrieval.pieces)}});
  }
  run.ws.RecordStage("matching", figures, options);
  run.ws.MarkStageDone("matching", fp);
  run.summary.stages_run.push_back("matching");
  return fp;
}

Reconstruction RunMapping(SparseRun& run, const IngestResult& in, const fs::path& images_dir,
                          const std::string& fp_matching) {
  OptionList options;
  options.Add("fix_intrinsics", run.opt.fix_intrinsics);
  const std::size_t n = in.images.size();
  // Named only when not COLMAP's own, so that such a mapping keeps the fingerprint it had.
  const double ratio = ResolveGlobalBaRatio(run.opt, n);
  if (ratio != kColmapGlobalBaRatio) options.Add("global_ba_ratio", ratio);
  if (run.opt.min_pose_inliers != kColmapMinPoseInliers) options.Add("min_pose_inliers", run.opt.min_pose_inliers);
  const MapperKind kind = ResolveMapper(run.opt, n);
  // Named only when hierarchical, so that an incremental mapping keeps the fingerprint it had.
  if (kind == MapperKind::kHierarchical) options.Add("mapper", MapperKindName(kind)).Add("leaf_images", run.opt.leaf_images);
  // Named only when not the default, so that earlier mappings keep the fingerprints they had.
  if (!run.opt.join_models) options.Add("join_models", false);
  if (!run.opt.rematch_unregistered) options.Add("rematch_unregistered", false);
  else if (run.opt.rematch_max_pairs != SparseOptions{}.rematch_max_pairs) options.Add("rematch_max_pairs", run.opt.rematch_max_pairs);
  const std::string fp = Fingerprint(fp_matching + "|mapper|" + options.Text());
  if (run.ws.StageDone("mapping", fp) && HasModel(run.ws.sparse_model())) {
    run.summary.stages_skipped.push_back("mapping");
    return ReadModel(run.ws.sparse_model());
  }
  run.ws.ClearStage("mapping");
  const Stopwatch clock;
  // A failed mapping leaves none of these; what a killed one left goes now.
  TempFiles temp({run.ws.sparse_tmp(), run.ws.sparse_staged(), run.ws.sparse_previous()});
  fs::remove_all(run.ws.sparse_previous());
  RunColmapMapper(run, n, images_dir, kind);
  auto [count, model] = AdoptModels(run.ws);
  const RematchFigures rematch = count == 0 ? RematchFigures{} : RematchUnregistered(run, n, images_dir, kind, count, model);
  const JoinFigures join = JoinModelsThroughSharedImages(run, images_dir, count, model);
  const std::string log = (run.ws.log_dir() / "mapping.log").string();
  if (count == 0 || model.images.size() < 3)
    throw Error(ErrorKind::kReconstructionFailed,
                std::to_string(count == 0 ? 0 : model.images.size()) + " of " + std::to_string(n) +
                    " images registered: too little overlap or texture (log: " + log + ")");
  run.summary.models = count;
  WriteModelsList(run.ws, in, model);
  std::vector<std::string> warnings;
  if (rematch.over_budget)
    warnings.push_back("images outside the largest model not matched again: more than " +
                       std::to_string(run.opt.rematch_max_pairs) + " pairs");
  if (model.images.size() < n) {
    warnings.push_back(std::to_string(model.images.size()) + " of " + std::to_string(n) +
                       " images registered in the largest model (" + std::to_string(count) + " models)");
    run.summary.warnings.push_back(warnings.back());
  }
  run.ws.RecordStage("mapping", {{"seconds", clock.Seconds()}, {"images", static_cast<double>(n)},
                                 {"hierarchical", kind == MapperKind::kHierarchical ? 1.0 : 0.0},
                                 {"registered", static_cast<double>(model.images.size())},
                                 {"models", static_cast<double>(count)},
                                 {"rematch_pairs", static_cast<double>(rematch.pairs)},
                                 {"rematch_verified_pairs", static_cast<double>(rematch.verified)},
                                 {"registered_first_mapping", static_cast<double>(rematch.registered_before)},
                                 {"second_mapping", rematch.remapped ? (rematch.kept ? 1.0 : 0.5) : 0.0},
                                 {"joins_tried", static_cast<double>(join.tried)},
                                 {"models_joined", static_cast<double>(join.joined)},
                                 {"images_joined", static_cast<double>(join.joined_images)},
                                 {"points", static_cast<double>(model.points3D.size())},
                                 {"mean_reprojection_error_px", model.MeanReprojectionError()}},
                     options, warnings);
  run.ws.MarkStageDone("mapping", fp);
  run.summary.stages_run.push_back("mapping");
  return std::move(model);
}

}  // namespace metricsfm
