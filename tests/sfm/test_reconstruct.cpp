// The sparse reconstruction controller end to end on a generated room.
#include <gtest/gtest.h>

#include <exiv2/exiv2.hpp>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <algorithm>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/io.hpp"
#include "metricsfm/pipeline/artifacts.hpp"
#include "metricsfm/pipeline/sparse_stage.hpp"
#include "metricsfm/synth.hpp"
#include "support/dense_score.hpp"
#include "support/similarity_fit.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

// The demo preset, seed 3, written to dir/scene: 30 images once round the room (fewer leave too
// little overlap between views).
SynthConfig DemoRoom(const fs::path& dir) {
  SynthConfig cfg = SynthPreset("demo");
  cfg.seed = 3;
  WriteSynthDataset(cfg, dir / "scene");
  return cfg;
}

// Options that reconstruct DemoRoom(dir) quickly.
SparseOptions DemoRoomOptions(const fs::path& dir) {
  SparseOptions opt;
  opt.images = dir / "scene" / "images";
  opt.features.max_features = 3000;
  return opt;
}

// DemoRoomOptions with two retrieval neighbours an image, no bridging pairs and one mapping: too
// few pairs to carry the loop round the room in one model at COLMAP's 30 pose inliers.
SparseOptions TwoNeighbourOptions(const fs::path& dir) {
  SparseOptions opt = DemoRoomOptions(dir);
  opt.matcher = MatcherKind::kRetrieval;
  opt.retrieval.neighbours = 2;
  opt.retrieval.bridge_rounds = 0;
  opt.rematch_unregistered = false;
  opt.min_pose_inliers = 30;
  return opt;
}

}  // namespace

TEST(Reconstruct, SparseModelOfAGeneratedRoomThenResumeAndForce) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  const SynthConfig cfg = DemoRoom(dir.path());
  std::ofstream(dir / "scene" / "images" / "zz_broken.jpg") << "\xff\xd8 not really";

  SparseOptions opt = DemoRoomOptions(dir.path());
  Workspace ws(dir / "ws");
  const SparseSummary s = RunSparse(opt, ws);
  EXPECT_EQ(s.images, 30u) << "the corrupt file is skipped";
  EXPECT_EQ(s.registered, 30u);
  EXPECT_LT(s.mean_reprojection_error, 1.0);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("zz_broken.jpg"), std::string::npos);
  EXPECT_TRUE(HasModel(ws.sparse_model()));
  EXPECT_TRUE(fs::exists(ws.log_dir() / "mapping.log"));
  std::ifstream report(ws.report());
  const auto j = nlohmann::json::parse(report);
  for (const char* stage : {"ingest", "features", "matching", "mapping"}) EXPECT_TRUE(j["stages"].contains(stage)) << stage;
  EXPECT_EQ(j["stages"]["mapping"]["registered"], 30.0);
  EXPECT_GT(j["stages"]["features"]["keypoints"].get<double>(), 30 * 300.0);

  // Same inputs and options: every stage is skipped, the model is untouched.
  const auto before = fs::last_write_time(ws.sparse_model() / "points3D.bin");
  const SparseSummary again = RunSparse(opt, ws);
  EXPECT_TRUE(again.stages_run.empty());
  EXPECT_EQ(again.stages_skipped.size(), 4u);
  EXPECT_EQ(fs::last_write_time(ws.sparse_model() / "points3D.bin"), before);

  // Another option reruns from the stage it affects; here COLMAP's own sequential matcher.
  opt.matcher = MatcherKind::kSequential;
  opt.matching_backend = MatchingBackend::kColmap;
  opt.retrieval.loop_neighbours = 0;  // COLMAP's loop detection would first build its vocabulary tree (minutes)
  const SparseSummary seq = RunSparse(opt, ws);
  EXPECT_EQ(seq.stages_run, (std::vector<std::string>{"matching", "mapping"}));
  EXPECT_GE(seq.registered, 15u) << "sequential pairs only: weaker than exhaustive on a loop, but a model";
  EXPECT_TRUE(fs::exists(ws.log_dir() / "matching.log"));

  // A workspace of another scene is refused unless forced.
  SynthConfig other = cfg;
  other.seed = 4;
  other.num_images = 4;
  other.width = 160;
  other.height = 120;
  WriteSynthDataset(other, dir / "other");
  SparseOptions o2 = opt;
  o2.images = dir / "other" / "images";
  EXPECT_NE(test::ErrorMessage([&] { RunSparse(o2, ws); }).find("already holds another scene (30 images"),
            std::string::npos);
  EXPECT_TRUE(HasModel(ws.sparse_model())) << "the earlier result survives the refusal";
}

TEST(Reconstruct, RetrievalPairsRegisterAShuffledRoomWithAFractionOfThePairs) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  DemoRoom(dir.path());
  // The photos under names in no capture order, as a cloud service renames them.
  std::vector<fs::path> photos;
  for (const auto& e : fs::directory_iterator(dir / "scene" / "images")) photos.push_back(e.path());
  std::sort(photos.begin(), photos.end());
  std::mt19937 rng(11);
  std::shuffle(photos.begin(), photos.end(), rng);
  fs::create_directories(dir / "shuffled");
  for (std::size_t i = 0; i < photos.size(); ++i)
    fs::copy_file(photos[i], dir / "shuffled" / ("p" + std::to_string(1000 + i) + ".jpg"));
  SparseOptions opt = DemoRoomOptions(dir.path());
  opt.images = dir / "shuffled";
  opt.matcher = MatcherKind::kRetrieval;
  opt.retrieval.neighbours = 8;
  Workspace ws(dir / "ws");
  const SparseSummary s = RunSparse(opt, ws);
  EXPECT_EQ(s.registered, 30u);
  auto matching = [&] { return nlohmann::json::parse(ReadFileToString(ws.report()))["stages"]["matching"]; };
  const auto m = matching();
  EXPECT_EQ(m["retrieval"], 1.0);
  EXPECT_LE(m["pairs"].get<double>(), 30 * 8.0) << "at most k pairs an image";
  EXPECT_LT(m["pairs"].get<double>(), 0.55 * 435) << "exhaustive: 435";
  EXPECT_EQ(m["pieces"], 1.0);
  EXPECT_EQ(m["capture_pairs"], 0.0) << "no EXIF time, no capture order";
  EXPECT_EQ(m["vocabulary_cached"], 0.0);
  EXPECT_TRUE(fs::exists(ws.vocabulary()));
  // Another k matches again with the vocabulary it has.
  opt.retrieval.neighbours = 6;
  EXPECT_EQ(RunSparse(opt, ws).stages_run, (std::vector<std::string>{"matching", "mapping"}));
  EXPECT_EQ(matching()["vocabulary_cached"], 1.0);
  EXPECT_LT(matching()["pairs"].get<double>(), m["pairs"].get<double>());

  // With EXIF capture times (the true order, 2 s apart) each photo is also paired with the next three.
  opt.retrieval.neighbours = 8;
  for (std::size_t i = 0; i < photos.size(); ++i) {
    const std::size_t taken = static_cast<std::size_t>(std::stoi(photos[i].stem().string().substr(4)));  // img_NNNN
    auto image = Exiv2::ImageFactory::open((dir / "shuffled" / ("p" + std::to_string(1000 + i) + ".jpg")).string());
    image->readMetadata();
    char stamp[32];
    std::snprintf(stamp, sizeof(stamp), "2026:05:01 10:%02zu:%02zu", taken * 2 / 60, taken * 2 % 60);
    image->exifData()["Exif.Photo.DateTimeOriginal"] = std::string(stamp);
    image->writeMetadata();
  }
  EXPECT_EQ(RunSparse(opt, ws).registered, 30u);
  EXPECT_EQ(matching()["capture_pairs"], 29 + 28 + 27.0);
}

TEST(Reconstruct, ImagesTheFirstMappingLeftOutAreMatchedAgainAndMapped) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  DemoRoom(dir.path());
  // At the default 12 pose inliers these pairs register all 30 images at once.
  SparseOptions opt = TwoNeighbourOptions(dir.path());
  Workspace once(dir / "once");
  const std::size_t first = RunSparse(opt, once).registered;
  ASSERT_LT(first, 30u) << "the scene no longer leaves images out: the test needs another";
  auto mapping = [](const Workspace& ws) { return nlohmann::json::parse(ReadFileToString(ws.report()))["stages"]["mapping"]; };
  EXPECT_EQ(mapping(once)["second_mapping"], 0.0);
  // WS/sparse_models.json: every image once, in a model or left out, the largest model first.
  const SparseModelsList list = ReadSparseModelsList(once.sparse_models_list());
  ASSERT_FALSE(list.models.empty());
  EXPECT_EQ(list.models[0].size(), first);
  std::set<std::string> seen(list.unregistered.begin(), list.unregistered.end());
  std::size_t listed = list.unregistered.size();
  for (const auto& m : list.models) {
    EXPECT_LE(m.size(), first);
    listed += m.size();
    seen.insert(m.begin(), m.end());
  }
  EXPECT_EQ(seen.size(), 30u) << "every image named";
  EXPECT_GE(listed, 30u);
  EXPECT_TRUE(seen.count("img_0000.png") || seen.count("img_0000.jpg"));

  opt.rematch_unregistered = true;
  Workspace ws(dir / "ws");
  const SparseSummary s = RunSparse(opt, ws);
  const auto m = mapping(ws);
  EXPECT_EQ(m["registered_first_mapping"], static_cast<double>(first));
  EXPECT_GT(s.registered, first);
  EXPECT_GE(s.registered, first + 10) << "first mapping " << first;  // 13 -> 25 here; exhaustive pairs: 30
  EXPECT_EQ(m["second_mapping"], 1.0) << "the second mapping's model kept";
  EXPECT_TRUE(fs::exists(ws.log_dir() / "mapping.log"));
  EXPECT_TRUE(fs::exists(ws.log_dir() / "mapping_first.log")) << "the first mapping's log kept beside the second's";
  EXPECT_FALSE(fs::exists(once.log_dir() / "mapping_first.log"));
  // Every pair of a left-out image with an image it was not paired with: at most 29 each.
  EXPECT_GT(m["rematch_pairs"].get<double>(), 0.0);
  EXPECT_LE(m["rematch_pairs"].get<double>(), (30.0 - first) * 29);
  EXPECT_GT(m["rematch_verified_pairs"].get<double>(), 0.0);
  EXPECT_EQ(ReadModel(ws.sparse_model()).images.size(), s.registered);
  const SparseModelsList after = ReadSparseModelsList(ws.sparse_models_list());
  EXPECT_EQ(after.models.at(0).size(), s.registered) << "the list follows the second mapping";
  EXPECT_FALSE(fs::exists(ws.sparse_previous())) << "the first mapping's models are not left behind";
  // Resumed as it is; a budget too small for the pass maps once and says why.
  EXPECT_EQ(RunSparse(opt, ws).stages_skipped.back(), "mapping");
  opt.rematch_max_pairs = 10;
  Workspace small(dir / "small");
  EXPECT_EQ(RunSparse(opt, small).registered, first);
  const auto warnings = nlohmann::json::parse(ReadFileToString(small.report()))["stage_warnings"]["mapping"].dump();
  EXPECT_NE(warnings.find("not matched again: more than 10 pairs"), std::string::npos) << warnings;
}

// A kitchen-diner of the scale corpus (seed 3002, 40 photos of 800 x 600): COLMAP maps it as two
// models of 21 and 20 images, its second model having registered one image of the first (the walk's
// two halves meet through few points). The join puts them in one model, where the generator put the
// cameras, and the mapping's report says so.
TEST(Reconstruct, ModelsSharingACameraAreJoinedIntoOne) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  SynthConfig cfg;
  cfg.seed = 3002;
  cfg.room_kind = RoomKind::kKitchenDiner;
  cfg.min_width = 3;
  cfg.max_width = 7;
  cfg.heights = SurveyedFurnitureHeights();
  WriteSynthDataset(cfg, dir / "scene");
  SparseOptions opt;
  opt.images = dir / "scene" / "images";
  opt.join_models = false;
  Workspace apart(dir / "apart");
  RunSparse(opt, apart);
  const SparseModelsList list = ReadSparseModelsList(apart.sparse_models_list());
  ASSERT_GE(list.models.size(), 2u) << "the room maps as one model: the test needs another";
  std::set<std::string> first(list.models[0].begin(), list.models[0].end()), shared, names = first;
  for (const auto& n : list.models[1]) (first.count(n) ? shared : names).insert(n);
  ASSERT_FALSE(shared.empty()) << "the two models share no image: the test needs another";
  ASSERT_GT(names.size(), list.models[0].size());

  opt.join_models = true;
  Workspace ws(dir / "ws");
  const SparseSummary s = RunSparse(opt, ws);
  const auto mapping = nlohmann::json::parse(ReadFileToString(ws.report()))["stages"]["mapping"];
  EXPECT_EQ(mapping["models_joined"], 1.0) << mapping.dump();
  EXPECT_EQ(mapping["models"], 1.0);
  EXPECT_EQ(s.registered, names.size()) << "both models' images";
  EXPECT_EQ(mapping["images_joined"].get<double>(), static_cast<double>(names.size() - list.models[0].size()));
  EXPECT_LT(s.mean_reprojection_error, 1.0);
  EXPECT_EQ(ReadSparseModelsList(ws.sparse_models_list()).models.size(), 1u);
  EXPECT_FALSE(fs::exists(ws.sparse_tmp())) << "the join's scratch models are not left behind";
  std::map<std::string, Eigen::Vector3d> centres;
  for (const auto& [id, im] : ReadModel(ws.sparse_model()).images) centres[im.name] = im.ProjectionCenter();
  const double rms = test::FitSimilarity(centres, test::TruthCenters(dir / "scene" / "truth.json")).rms;
  std::printf("apart: %zu + %zu images sharing %zu; joined: %zu, camera centres %.1f mm RMS\n", list.models[0].size(),
              list.models[1].size(), shared.size(), s.registered, 1000 * rms);
  EXPECT_LT(rms, 0.03) << "camera centres, metres, after a similarity (the room is 3-7 m across)";
}

// COLMAP's 30 pose inliers leave out images that see the room through one or two neighbours'
// few triangulated points; the default (12) registers them, and where they land is checked
// against the truth. Only the mapping reruns when the threshold changes: matching is resumed.
TEST(Reconstruct, ImagesWithFewPoseInliersRegisterAtTheDefaultThreshold) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  DemoRoom(dir.path());
  SparseOptions opt = TwoNeighbourOptions(dir.path());
  Workspace ws(dir / "ws");
  const std::size_t colmaps = RunSparse(opt, ws).registered;
  ASSERT_LT(colmaps, 30u) << "the scene no longer leaves images out at 30 inliers: the test needs another";
  const auto truth = test::TruthCenters(dir / "scene" / "truth.json");
  auto centre_rms = [&] {
    std::map<std::string, Eigen::Vector3d> centres;
    for (const auto& [id, im] : ReadModel(ws.sparse_model()).images) centres[im.name] = im.ProjectionCenter();
    return test::FitSimilarity(centres, truth).rms;
  };
  const double rms30 = centre_rms();
  opt.min_pose_inliers = SparseOptions{}.min_pose_inliers;
  const SparseSummary s = RunSparse(opt, ws);
  EXPECT_NE(std::find(s.stages_skipped.begin(), s.stages_skipped.end(), "matching"), s.stages_skipped.end());
  EXPECT_EQ(s.stages_run.back(), "mapping");
  EXPECT_GE(s.registered, colmaps + 3) << "30 inliers: " << colmaps;
  const double rms = centre_rms();
  std::printf("pose inliers 30: %zu of 30 registered, camera centres %.1f mm RMS; 12: %zu, %.1f mm\n", colmaps,
              1000 * rms30, s.registered, 1000 * rms);
  EXPECT_LT(rms, 0.02) << "camera centres, metres, after a similarity (the room is 4-5 m across)";
  opt.min_pose_inliers = 5;
  const std::string error = test::ErrorMessage([&] { opt.Check(); }, ErrorKind::kUsage);
  EXPECT_NE(error.find("--mapper-min-pose-inliers"), std::string::npos) << error;
}

// The widest gap in name order that a verified pair spans.
std::size_t WidestVerifiedGap(const Workspace& ws) {
  const Database db(ws.database());
  std::map<std::uint32_t, std::size_t> place;
  for (const auto& im : db.ReadImages()) place[im.image_id] = place.size();  // name order
  std::size_t widest = 0;
  for (const auto& [pair_id, rows] : db.TwoViewGeometryPairs()) {
    const auto [a, b] = PairIdToImagePair(pair_id);
    const std::size_t pa = place.at(a), pb = place.at(b);
    if (rows > 0) widest = std::max(widest, pa > pb ? pa - pb : pb - pa);
  }
  return widest;
}

TEST(Reconstruct, SequentialPairsCloseTheWalksLoopByRetrieval) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  DemoRoom(dir.path());  // a walk round the room: its last photos look where its first ones did
  SparseOptions opt = DemoRoomOptions(dir.path());
  opt.matcher = MatcherKind::kSequential;
  Workspace ws(dir / "ws");
  EXPECT_EQ(RunSparse(opt, ws).registered, 30u);
  const auto m = nlohmann::json::parse(ReadFileToString(ws.report()))["stages"]["matching"];
  EXPECT_EQ(m["sequential"], 1.0);
  EXPECT_LE(m["loop_pairs"].get<double>(), 30 * 5.0) << "at most k loop pairs an image";
  EXPECT_GT(m["loop_verified_pairs"].get<double>(), 0.0);
  // Overlap 10 with doubling steps reaches 20 places; a loop pair joins the walk's end to its start.
  EXPECT_GE(WidestVerifiedGap(ws), 25u);

  opt.retrieval.loop_neighbours = 0;
  opt.rematch_unregistered = false;  // what the pairing alone verifies (a second pass would pair left-out images widely)
  EXPECT_EQ(RunSparse(opt, ws).stages_run, (std::vector<std::string>{"matching", "mapping"}));
  EXPECT_LE(WidestVerifiedGap(ws), 20u) << "sequential pairs alone never reach round the loop";
  EXPECT_FALSE(nlohmann::json::parse(ReadFileToString(ws.report()))["stages"]["matching"].contains("loop_pairs"));
}

TEST(Reconstruct, HierarchicalMapperMapsClustersAndMergesThem) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  DemoRoom(dir.path());
  SparseOptions opt = DemoRoomOptions(dir.path());
  opt.mapper = MapperKind::kHierarchical;
  opt.leaf_images = 12;  // 30 photos: clusters of 12 and their overlap, merged into one model
  Workspace ws(dir / "ws");
  const SparseSummary s = RunSparse(opt, ws);
  EXPECT_GE(s.registered, 28u);
  EXPECT_EQ(s.models, 1u);
  const auto mapping = [&] { return nlohmann::json::parse(ReadFileToString(ws.report()))["stages"]["mapping"]; };
  EXPECT_EQ(mapping()["hierarchical"], 1.0);
  EXPECT_NE(ReadFileToString(ws.log_dir() / "mapping.log").find("hierarchical_mapper"), std::string::npos);
  EXPECT_NE(ReadFileToString(ws.log_dir() / "mapping.log").find("--leaf_max_num_images 12"), std::string::npos);
  // Auto maps 30 images incrementally: only the mapping reruns.
  opt.mapper = MapperKind::kAuto;
  EXPECT_EQ(RunSparse(opt, ws).stages_run, (std::vector<std::string>{"mapping"}));
  EXPECT_EQ(mapping()["hierarchical"], 0.0);
  // 30 images: COLMAP's own step between global adjustments; a wider one is another mapping.
  const auto log = [&] { return ReadFileToString(ws.log_dir() / "mapping.log"); };
  EXPECT_NE(log().find("--Mapper.ba_global_images_ratio 1.1 --Mapper.ba_global_points_ratio 1.1"), std::string::npos);
  opt.global_ba_ratio = 1.4;
  EXPECT_EQ(RunSparse(opt, ws).stages_run, (std::vector<std::string>{"mapping"}));
  EXPECT_NE(log().find("--Mapper.ba_global_images_ratio 1.4 --Mapper.ba_global_points_ratio 1.4"), std::string::npos);
}

TEST(Reconstruct, KnownCalibrationIsUsedAndKeptFixed) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  const Camera truth = GenerateScene(DemoRoom(dir.path())).camera;
  SparseOptions opt = DemoRoomOptions(dir.path());
  Workspace ws(dir / "ws");

  // Bad calibrations are refused before anything is written, each naming the option.
  opt.camera_model = "PINHOLE";
  opt.camera_params = {500, 500, 320};
  EXPECT_NE(test::ErrorMessage([&] { RunSparse(opt, ws); }, ErrorKind::kBadInput).find("PINHOLE takes 4 parameters"),
            std::string::npos);
  opt.camera_model = "PINHOLEX";
  EXPECT_NE(test::ErrorMessage([&] { RunSparse(opt, ws); }, ErrorKind::kBadInput).find("unknown camera model"),
            std::string::npos);
  opt.camera_model = "PINHOLE";
  opt.camera_params = {500, 500, 320, 900};
  EXPECT_NE(test::ErrorMessage([&] { RunSparse(opt, ws); }, ErrorKind::kBadInput).find("does not fit the 640 x 480"),
            std::string::npos);
  opt.camera_model.clear();
  EXPECT_NE(test::ErrorMessage([&] { RunSparse(opt, ws); }, ErrorKind::kBadInput).find("give both"), std::string::npos);
  EXPECT_FALSE(fs::exists(ws.database()));

  // The generator's own camera, fixed: the model keeps it to the last digit and registers all.
  opt.camera_model = std::string(truth.Info().name);
  opt.camera_params = truth.params;
  opt.fix_intrinsics = true;
  const SparseSummary s = RunSparse(opt, ws);
  EXPECT_EQ(s.registered, 30u);
  const Reconstruction model = ReadModel(ws.sparse_model());
  ASSERT_EQ(model.cameras.size(), 1u);
  const Camera& got = model.cameras.begin()->second;
  EXPECT_EQ(got.model, truth.model);
  ASSERT_EQ(got.params.size(), truth.params.size());
  for (std::size_t i = 0; i < truth.params.size(); ++i) EXPECT_DOUBLE_EQ(got.params[i], truth.params[i]) << i;
  const std::string log = ReadFileToString(ws.log_dir() / "mapping.log");
  EXPECT_NE(log.find("--Mapper.ba_refine_focal_length 0"), std::string::npos);
  // Resume: the same calibration skips every stage; letting the mapper refine it redoes mapping only.
  EXPECT_TRUE(RunSparse(opt, ws).stages_run.empty());
  opt.fix_intrinsics = false;
  EXPECT_EQ(RunSparse(opt, ws).stages_run, (std::vector<std::string>{"mapping"}));
}

TEST(Reconstruct, TooLittleOverlapIsAReconstructionFailure) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  // Two unrelated rooms, one image each from far apart: nothing to start a model from.
  for (int seed : {5, 6}) {
    SynthConfig cfg = SynthPreset("demo");
    cfg.seed = static_cast<std::uint64_t>(seed);
    cfg.num_images = 1;
    cfg.width = 320;
    cfg.height = 240;
    WriteSynthDataset(cfg, dir / ("s" + std::to_string(seed)));
    fs::create_directories(dir / "images");
    fs::copy_file(dir / ("s" + std::to_string(seed)) / "images" / "img_0000.jpg", dir / "images" / ("room" + std::to_string(seed) + ".jpg"));
  }
  SparseOptions opt;
  opt.images = dir / "images";
  Workspace ws(dir / "ws");
  const std::string msg = test::ErrorMessage([&] { RunSparse(opt, ws); }, ErrorKind::kReconstructionFailed);
  EXPECT_NE(msg.find("of 2 images registered"), std::string::npos) << msg;
}

TEST(Reconstruct, VideoKeyframesAllRegister) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  SynthConfig cfg = SynthPreset("video");  // 30 fps walk with motion blur
  cfg.seed = 3;
  cfg.num_images = 120;
  cfg.width = 640;
  cfg.height = 480;
  WriteSynthDataset(cfg, dir / "scene");
  SparseOptions opt;
  opt.video = dir / "scene" / "video.mp4";
  Workspace ws(dir / "ws");
  const SparseSummary s = RunSparse(opt, ws);
  EXPECT_EQ(s.video_frames, 120);
  EXPECT_LE(s.images * 3, 120u) << "at most a third of the frames kept";
  EXPECT_GE(s.images, 5u);
  EXPECT_EQ(s.registered, s.images) << "every keyframe registers";
  EXPECT_EQ(s.stages_run.front(), "video");
}

TEST(Reconstruct, VideoMadeFromTheTumFrames) {
  METRICSFM_REQUIRE_COLMAP();
  METRICSFM_REQUIRE_SHARED_DATA(tum, "tum_fr3_long_office");
  test::TempDir dir;
  // The 17 frames (1 Hz) as a 30 fps MP4: each frame held for a second, as a phone video that
  // pauses and moves; the keyframe selector must keep one per held frame at most.
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(tum / "rgb")) frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  {
    const cv::Mat first = cv::imread(frames[0].string());
    cv::VideoWriter out((dir / "tum.mp4").string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30, first.size());
    ASSERT_TRUE(out.isOpened());
    for (const auto& f : frames) {
      const cv::Mat img = cv::imread(f.string());
      for (int k = 0; k < 30; ++k) out.write(img);
    }
  }
  SparseOptions opt;
  opt.video = dir / "tum.mp4";
  Workspace ws(dir / "ws");
  const SparseSummary s = RunSparse(opt, ws);
  EXPECT_EQ(s.video_frames, 17 * 30);
  EXPECT_LE(s.images * 3, static_cast<std::size_t>(s.video_frames));
  EXPECT_GE(s.images, 10u);
  EXPECT_EQ(s.registered, s.images) << "every keyframe registers";
}
