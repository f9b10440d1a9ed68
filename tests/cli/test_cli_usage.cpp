// Every command line of README.md's "Usage" block, run as a user runs it on generated rooms.
// The demo room is reconstructed once (support/demo_room.hpp) and the tests read it or work on
// copies.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/io.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "support/cli.hpp"
#include "support/demo_room.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
using test::CliResult;
using test::RunCli;
namespace fs = std::filesystem;

namespace {

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  if (!in) ADD_FAILURE() << p << " is absent";
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

}  // namespace

// metricsfm reconstruct --images photos/ --workspace ws/
TEST(CliUsage, ReconstructWritesTheSparseAndDenseModelOnly) {
  METRICSFM_REQUIRE_DEMO(demo);
  EXPECT_FALSE(demo.metric_after_reconstruct) << "reconstruct stops before the scale";
  const Reconstruction sparse = ReadModel(demo.ws / "sparse" / "0");
  EXPECT_EQ(sparse.images.size(), 30u);
  EXPECT_GT(sparse.points3D.size(), 1000u);
  EXPECT_GT(ReadPly(demo.ws / "dense" / "fused.ply").size(), 50000u);
  EXPECT_NE(demo.reconstruct.out.find("30 of 30 images registered"), std::string::npos) << demo.reconstruct.out;
}

// metricsfm run --images photos/ --workspace ws/, then metricsfm evaluate against the room's truth.
// The run resumes what reconstruct did. The scale is pinned near its measured figure (-0.86 %,
// docs/benchmarks.md): the pipeline is deterministic, so a drift beyond 1.5 % is a change of
// behaviour, not noise.
TEST(CliUsage, RunThenEvaluateAGeneratedRoom) {
  METRICSFM_REQUIRE_DEMO(demo);
  EXPECT_NE(demo.run.out.find("resumed: "), std::string::npos) << demo.run.out;
  for (const char* f : {"metric/cameras.bin", "metric/images.bin", "metric/points3D.bin", "metric/fused.ply",
                        "metric/fused.las", "metric/segments.ply", "metric/transform.json", "aligned/segments.json",
                        "report.html"})
    EXPECT_TRUE(fs::is_regular_file(demo.ws / f)) << f;
  const auto transform = ReadJson(demo.ws / "metric" / "transform.json");
  for (const char* key : {"scale", "scale_sigma", "rotation", "translation", "matrix", "evidence"})
    EXPECT_TRUE(transform.contains(key)) << key;

  test::TempDir dir;
  // The LAS beside the PLY is the same cloud: convert reads it back to PLY, point for point.
  const auto las = RunCli({"convert", "-i", (demo.ws / "metric" / "fused.las").string(), "-o", (dir / "from_las.ply").string()});
  ASSERT_EQ(las.rc, 0) << las.out;
  const PointCloud ply = ReadPly(demo.ws / "metric" / "fused.ply"), back = ReadPly(dir / "from_las.ply");
  ASSERT_EQ(back.size(), ply.size());
  ASSERT_TRUE(back.has_colors());
  for (std::size_t i = 0; i < ply.size(); i += 97) {
    EXPECT_LT((back.positions[i] - ply.positions[i]).norm(), 1e-4f) << i;
    EXPECT_EQ(back.colors[i], ply.colors[i]) << i;
  }
  const auto eval = RunCli({"evaluate", "--workspace", demo.ws.string(), "--reference", (demo.scene / "scan.ply").string(),
                            "--reference-poses", (demo.scene / "truth.json").string(), "--out", (dir / "eval").string(),
                            "--quiet"});
  ASSERT_EQ(eval.rc, 0) << eval.out;
  const auto e = ReadJson(dir / "eval" / "eval.json");
  std::printf("demo room end to end: scale error %+.2f %%\n", e["scale_error_pct"].get<double>());
  EXPECT_LT(std::abs(e["scale_error_pct"].get<double>()), 1.5) << eval.out;
  EXPECT_LT(e["gravity_error_deg"].get<double>(), 1.0) << eval.out;
  EXPECT_TRUE(fs::is_regular_file(dir / "eval" / "report.html"));
}

// metricsfm measure --workspace ws/: run wrote room.json; the room's truth (synth's truth.json)
// lies in every interval, and the figures are within 3 % (the demo's scale error is -0.86 %).
TEST(CliUsage, MeasureTheDemoRoom) {
  METRICSFM_REQUIRE_DEMO(demo);
  EXPECT_NE(demo.run.out.find("measure: width "), std::string::npos) << demo.run.out;
  // A copy of what measure reads, so that this test writes nothing the others read.
  test::TempDir dir;
  const fs::path ws = dir / "ws";
  for (const char* p : {".metricsfm-workspace", "report.json", "aligned/segments.json", "metric/segments.ply",
                        "metric/transform.json", "metric/room.json", "state/measure.json"}) {
    fs::create_directories((ws / p).parent_path());
    fs::copy_file(demo.ws / p, ws / p);
  }
  const auto again = RunCli({"measure", "--workspace", ws.string()});
  ASSERT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("(resumed)"), std::string::npos) << again.out;
  // Measured before the floor plans existed: the resumed stage draws them.
  EXPECT_TRUE(fs::is_regular_file(ws / "metric" / "floor_plan.svg"));
  EXPECT_TRUE(fs::is_regular_file(ws / "metric" / "floor_plan.dxf"));
  const auto room = ReadJson(ws / "metric" / "room.json");
  const auto truth = ReadJson(demo.scene / "truth.json")["room"];
  const double tw = std::min(truth["width"].get<double>(), truth["depth"].get<double>());
  const double tl = std::max(truth["width"].get<double>(), truth["depth"].get<double>());
  const std::pair<const char*, double> figures[] = {{"width", tw}, {"length", tl},
                                                    {"ceiling_height", truth["ceiling"].get<double>()}, {"floor_area", tw * tl}};
  for (const auto& [key, t] : figures) {
    const auto& f = room[key];
    if (std::string(key) == "ceiling_height" && f["value"].is_null()) {  // the demo's cameras look down at the room
      EXPECT_NE(f["basis"].get<std::string>().find("not seen"), std::string::npos) << f.dump();
      continue;
    }
    ASSERT_TRUE(f["value"].is_number()) << key << ": " << f.dump();
    const double v = f["value"].get<double>();
    std::printf("demo room %s: %.3f [%.3f, %.3f] against %.3f (%+.2f %%)\n", key, v, f["lo95"].get<double>(),
                f["hi95"].get<double>(), t, 100 * (v / t - 1));
    EXPECT_LT(std::abs(v / t - 1), std::string(key) == "floor_area" ? 0.06 : 0.03) << key;
    EXPECT_LE(f["lo95"].get<double>(), t) << key;
    EXPECT_GE(f["hi95"].get<double>(), t) << key;
  }
  EXPECT_TRUE(room["outline_complete"].get<bool>());
  EXPECT_EQ(room["walls"].size(), 4u);
  // The room's one door: its leaf and frame (7 cm each side) off the wall, the interval holding them.
  ASSERT_TRUE(room["doors"].is_array());
  double door_w = 0;
  const auto objects = ReadJson(demo.scene / "truth.json")["objects"];
  for (const auto& o : objects)
    if (o["class"] == "door") door_w = 2 * o["parts"][0]["half_size"][0].get<double>() + 2 * 0.07;
  ASSERT_EQ(room["doors"].size(), 1u) << room["doors"].dump();
  std::printf("demo room door: %.3f [%.3f, %.3f] against %.3f\n", room["doors"][0]["width"]["value"].get<double>(),
              room["doors"][0]["width"]["lo95"].get<double>(), room["doors"][0]["width"]["hi95"].get<double>(), door_w);
  EXPECT_LE(room["doors"][0]["width"]["lo95"].get<double>(), door_w);
  EXPECT_GE(room["doors"][0]["width"]["hi95"].get<double>(), door_w);
  const auto forced = RunCli({"measure", "--workspace", ws.string(), "--force", "--quiet"});
  ASSERT_EQ(forced.rc, 0) << forced.out;
  std::ifstream page(ws / "report.html");
  const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("<table id='room'>"), std::string::npos) << "the run report gains the room";
  EXPECT_NE(html.find("<div id='floor-plan'><svg"), std::string::npos) << "and its floor plan, inlined";
  char width_label[64];
  std::snprintf(width_label, sizeof width_label, "%.2f m \u00b1 ", room["width"]["value"].get<double>());
  EXPECT_NE(ReadFileToString(ws / "metric" / "floor_plan.svg").find(width_label), std::string::npos) << width_label;
  EXPECT_EQ(ReadJson(ws / "metric" / "room.json"), room) << "deterministic";
}

// metricsfm mesh --workspace ws/: a closed surface near the points. At COLMAP's defaults the mesh
// of this room is empty; at ours it holds, and 97 % of its vertices lie within 5 cm of the cloud.
TEST(CliUsage, MeshTheDemoRoom) {
  METRICSFM_REQUIRE_DEMO(demo);
  test::TempDir dir;
  const fs::path ws = dir / "ws";
  for (const char* p : {".metricsfm-workspace", "report.json", "metric/fused.ply", "metric/transform.json"}) {
    fs::create_directories((ws / p).parent_path());
    fs::copy_file(demo.ws / p, ws / p);
  }
  const auto mesh = RunCli({"mesh", "--workspace", ws.string()});
  ASSERT_EQ(mesh.rc, 0) << mesh.out;
  std::printf("%s", mesh.out.c_str());
  const auto stage = ReadJson(ws / "report.json")["stages"]["mesh"];
  EXPECT_GT(stage["faces"].get<double>(), 100000) << stage.dump();
  EXPECT_LT(stage["median_vertex_distance_m"].get<double>(), 0.02) << stage.dump();
  EXPECT_LT(stage["far_vertex_fraction"].get<double>(), 0.03) << stage.dump();
  EXPECT_EQ(ReadPly(ws / "metric" / "mesh.ply").size(), static_cast<std::size_t>(stage["vertices"].get<double>()));
  EXPECT_FALSE(fs::exists(ws / "metric" / "mesh_samples.tmp.ply")) << "the thinned samples are a temporary";
  EXPECT_GT(stage["peak_memory_mb"].get<double>(), 50) << "the mesher's own peak counts: " << stage.dump();
  const auto again = RunCli({"mesh", "--workspace", ws.string()});
  ASSERT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("(resumed)"), std::string::npos) << again.out;
  EXPECT_EQ(RunCli({"mesh", "--workspace", ws.string(), "--mesh-depth", "99"}).rc, 2);
}

// metricsfm evaluate --workspace ws/ --reference scan.ply (no poses: the clouds are registered).
TEST(CliUsage, EvaluateAgainstAScanOnly) {
  METRICSFM_REQUIRE_DEMO(demo);
  test::TempDir dir;
  const auto eval = RunCli({"evaluate", "--workspace", demo.ws.string(), "--reference", (demo.scene / "scan.ply").string(),
                            "--out", (dir / "eval").string(), "--quiet"});
  ASSERT_EQ(eval.rc, 0) << eval.out;
  const auto e = ReadJson(dir / "eval" / "eval.json");
  ASSERT_TRUE(e.contains("scale_error_pct")) << e.dump();
  EXPECT_LT(std::abs(e["scale_error_pct"].get<double>()), 3.0) << eval.out;
  EXPECT_TRUE(fs::is_regular_file(dir / "eval" / "report.html"));
}

// metricsfm info --model sparse/0
TEST(CliUsage, InfoCountsAModel) {
  METRICSFM_REQUIRE_DEMO(demo);
  const auto info = RunCli({"info", "--model", (demo.ws / "sparse" / "0").string()});
  ASSERT_EQ(info.rc, 0) << info.out;
  const Reconstruction m = ReadModel(demo.ws / "sparse" / "0");
  EXPECT_NE(info.out.find("images: 30\n"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("points3D: " + std::to_string(m.points3D.size()) + "\n"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("reprojection error"), std::string::npos) << info.out;
}

// metricsfm convert -i sparse/0 -o sparse_txt --format txt, and back to binary.
TEST(CliUsage, ConvertARealModelToTextAndBack) {
  METRICSFM_REQUIRE_DEMO(demo);
  test::TempDir dir;
  const std::string txt = (dir / "sparse_txt").string(), bin = (dir / "sparse_bin").string();
  ASSERT_EQ(RunCli({"convert", "-i", (demo.ws / "sparse" / "0").string(), "-o", txt, "--format", "txt"}).rc, 0);
  EXPECT_TRUE(fs::is_regular_file(dir / "sparse_txt" / "images.txt"));
  const Reconstruction original = ReadModel(demo.ws / "sparse" / "0");
  EXPECT_EQ(ReadModel(txt, ModelFormat::kText), original);
  ASSERT_EQ(RunCli({"convert", "-i", txt, "-o", bin, "--format", "bin"}).rc, 0);
  EXPECT_EQ(ReadModel(bin, ModelFormat::kBinary), original);
}

// metricsfm scale --model colmap/sparse/0 (its sparse points only; results beside it, in 0_metric/),
// and the same with --images photos/ for up from the photos' vertical edges.
TEST(CliUsage, ScaleAnyColmapModelWithAndWithoutItsImages) {
  METRICSFM_REQUIRE_DEMO(demo);
  test::TempDir dir;
  for (const char* name : {"plain", "lines"}) {
    fs::create_directories(dir / name);
    fs::copy(demo.ws / "sparse" / "0", dir / name / "0", fs::copy_options::recursive);
  }
  const auto plain = RunCli({"scale", "--model", (dir / "plain" / "0").string(), "--quiet"});
  const auto lines = RunCli({"scale", "--model", (dir / "lines" / "0").string(), "--images",
                             (demo.scene / "images").string(), "--quiet"});
  // The sparse points hold no furniture tops: the scale is refused (exit 5), the aligned model kept.
  for (const auto* r : {&plain, &lines}) {
    EXPECT_EQ(r->rc, 5) << r->out;
    EXPECT_NE(r->out.find("scale undetermined"), std::string::npos) << r->out;
  }
  EXPECT_EQ(ReadJson(dir / "plain" / "0_metric" / "aligned" / "alignment.json")["up_source"], "cameras+planes");
  EXPECT_EQ(ReadJson(dir / "lines" / "0_metric" / "aligned" / "alignment.json")["up_source"], "cameras+lines");
  EXPECT_EQ(ReadJson(dir / "plain" / "0_metric" / "metric" / "transform.json")["status"], "undetermined");
  EXPECT_EQ(ReadModel(dir / "lines" / "0_metric" / "metric" / "unscaled").images.size(), 30u);
  EXPECT_FALSE(fs::exists(demo.ws / "sparse" / "0_metric")) << "results go beside the model given";
}

// metricsfm run ... --region US: the run resumes a copy of the demo workspace up to the scale,
// which uses the US furniture standards; an unknown region is bad input.
TEST(CliUsage, RunWithARegion) {
  METRICSFM_REQUIRE_DEMO(demo);
  test::TempDir dir;
  fs::copy(demo.ws, dir / "ws", fs::copy_options::recursive);
  const auto us = RunCli({"run", "--images", (demo.scene / "images").string(), "--workspace", (dir / "ws").string(),
                          "--region", "US", "--quiet"});
  ASSERT_EQ(us.rc, 0) << us.out;
  EXPECT_NE(us.out.find("resumed: "), std::string::npos) << us.out;
  EXPECT_EQ(Lower(ReadJson(dir / "ws" / "metric" / "transform.json")["region"].get<std::string>()), "us");
  EXPECT_EQ(Lower(ReadJson(demo.ws / "metric" / "transform.json")["region"].get<std::string>()), "eu");
  // The region is checked where the priors are read, after the resumed reconstruction.
  const auto bad = RunCli({"run", "--images", (demo.scene / "images").string(), "--workspace", (dir / "ws").string(),
                           "--region", "Atlantis", "--quiet"});
  EXPECT_EQ(bad.rc, ExitCode(ErrorKind::kBadInput)) << bad.out;
  EXPECT_NE(bad.out.find("Atlantis"), std::string::npos) << bad.out;
}

// metricsfm synth --out room/ --seed 7, small: the same seed gives the same bytes on 1 or 2 threads.
TEST(CliUsage, SynthARoomTheSameOnAnyThreads) {
  test::TempDir dir;
  for (const char* threads : {"1", "2"}) {
    const auto r = RunCli({"--threads", threads, "synth", "--out", (dir / threads).string(), "--seed", "7", "--images", "3",
                           "--width", "160", "--height", "120", "--quiet"});
    ASSERT_EQ(r.rc, 0) << r.out;
  }
  const auto truth = ReadJson(dir / "1" / "truth.json");
  ASSERT_EQ(truth["images"].size(), 3u) << truth.dump().substr(0, 400);
  EXPECT_GT(ReadPly(dir / "1" / "scan.ply").size(), 10000u);
  std::size_t images = 0;
  for (const auto& f : fs::directory_iterator(dir / "1" / "images")) {
    ++images;
    EXPECT_EQ(ReadFileToString(f.path()), ReadFileToString(dir / "2" / "images" / f.path().filename())) << f.path();
  }
  EXPECT_EQ(images, 3u);
  EXPECT_EQ(ReadFileToString(dir / "1" / "truth.json"), ReadFileToString(dir / "2" / "truth.json"));
}

// metricsfm run --images ... --camera-model PINHOLE --camera-params fx,fy,cx,cy --fix-intrinsics, on
// the demo room's first 10 photos: the model keeps the calibration given, exactly.
TEST(CliUsage, RunWithAKnownFixedCalibration) {
  METRICSFM_REQUIRE_DEMO(demo);
  test::TempDir dir;
  fs::create_directories(dir / "images");
  std::vector<fs::path> photos;
  for (const auto& f : fs::directory_iterator(demo.scene / "images")) photos.push_back(f.path());
  std::sort(photos.begin(), photos.end());
  photos.resize(10);
  for (const auto& f : photos) fs::copy_file(f, dir / "images" / f.filename());
  const auto cam = ReadJson(demo.scene / "truth.json")["camera"];
  const auto p = cam["params"].get<std::vector<double>>();
  ASSERT_GE(p.size(), 3u) << cam.dump();
  // f, cx, cy of the generator's camera; a PINHOLE takes fx and fy. 0.5 px off on purpose: a
  // calibration that the mapper refined away would not stay at these values.
  const std::vector<double> given = {p[0] + 0.5, p[0] - 0.5, p[1], p[2]};
  std::string params;
  for (double v : given) params += (params.empty() ? "" : ",") + std::to_string(v);
  const std::string scene = dir.path().string();
  const auto run = RunCli({"run", "--images", scene + "/images", "--workspace", (dir / "ws").string(), "--camera-model",
                           "PINHOLE", "--camera-params", params, "--fix-intrinsics", "--quiet"});
  EXPECT_EQ(run.rc, 0) << run.out;
  EXPECT_TRUE(fs::is_regular_file(dir / "ws" / "metric" / "transform.json"));
  const Reconstruction m = ReadModel(dir / "ws" / "sparse" / "0");
  EXPECT_EQ(m.images.size(), 10u);
  ASSERT_EQ(m.cameras.size(), 1u);
  const Camera& c = m.cameras.begin()->second;
  EXPECT_EQ(std::string(c.Info().name), "PINHOLE");
  ASSERT_EQ(c.params.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(c.params[i], given[i], 1e-6) << i;
}

// metricsfm run --video walk.mp4 --workspace ws/, on a short generated walk.
TEST(CliUsage, RunFromAVideo) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  const std::string scene = (dir / "scene").string();
  ASSERT_EQ(RunCli({"synth", "--out", scene, "--seed", "3", "--preset", "video", "--images", "90", "--quiet"}).rc, 0);
  ASSERT_TRUE(fs::is_regular_file(dir / "scene" / "video.mp4"));
  const auto run = RunCli({"run", "--video", scene + "/video.mp4", "--workspace", (dir / "ws").string()});
  // Not pinned yet: 0, or 5 where the keyframes' cloud shows no furniture top (both measured
  // outcomes are deterministic; which one this walk gives is to be recorded).
  EXPECT_TRUE(run.rc == 0 || run.rc == 5) << run.out;
  EXPECT_NE(run.out.find("keyframes of 90 frames"), std::string::npos) << run.out;
  std::size_t frames = 0;
  for (const auto& f : fs::directory_iterator(dir / "ws" / "frames")) frames += f.is_regular_file();
  EXPECT_GE(frames, 8u);
  const Reconstruction m = ReadModel(dir / "ws" / "sparse" / "0");
  EXPECT_GE(double(m.images.size()), 0.8 * double(frames));
  EXPECT_TRUE(fs::is_regular_file(dir / "ws" / "dense" / "fused.ply"));

  // --max-keyframes thins them evenly (6 of the walk's 8 or more), and the model is made of those.
  const auto capped = RunCli({"reconstruct", "--video", scene + "/video.mp4", "--workspace", (dir / "ws6").string(),
                              "--sparse-only", "--max-keyframes", "6"});
  ASSERT_EQ(capped.rc, 0) << capped.out;
  EXPECT_NE(capped.out.find("video: 6 keyframes of 90 frames"), std::string::npos) << capped.out;
  std::size_t kept = 0;
  for (const auto& f : fs::directory_iterator(dir / "ws6" / "frames")) kept += f.is_regular_file();
  EXPECT_EQ(kept, 6u);
  const std::size_t registered = ReadModel(dir / "ws6" / "sparse" / "0").images.size();
  EXPECT_GE(registered, 4u);
  EXPECT_LE(registered, 6u);
}
