// The metricsfm program as a user runs it: help, version, exit codes, messages.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/synth.hpp"
#include "metricsfm/io.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "support/box_room.hpp"
#include "support/cli.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;

using test::RunCli;

TEST(Cli, Version) {
  const auto r = RunCli({"--version"});
  EXPECT_EQ(r.rc, 0);
  EXPECT_EQ(r.out.rfind("metricsfm 0.", 0), 0u) << r.out;
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* cmd : {"run", "reconstruct", "align", "scale", "evaluate", "synth", "convert", "info"}) {
    const auto r = RunCli({cmd, "--help"});
    EXPECT_EQ(r.rc, 0) << cmd;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << cmd << ": " << r.out;
  }
  const auto top = RunCli({"--help"});
  EXPECT_NE(top.out.find("--workspace"), std::string::npos);
  EXPECT_NE(top.out.find("--threads"), std::string::npos);
}

TEST(Cli, AlignOnItsOwnWritesTheAlignedFolderOnly) {
  test::TempDir dir;
  const std::string scene = (dir / "scene").string(), ws = (dir / "ws").string();
  ASSERT_EQ(RunCli({"synth", "--out", scene, "--seed", "2", "--images", "2", "--width", "160", "--height", "120",
                    "--quiet"}).rc, 0);
  const auto r = RunCli({"align", "--cloud", scene + "/scan.ply", "--workspace", ws, "--quiet"});
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("floor found"), std::string::npos) << r.out;
  const auto a = nlohmann::json::parse(std::ifstream(dir / "ws" / "aligned" / "alignment.json"));
  EXPECT_TRUE(a["floor_found"].get<bool>());
  EXPECT_GT(a["floor_share"].get<double>(), 0.02);
  const auto s = nlohmann::json::parse(std::ifstream(dir / "ws" / "aligned" / "segments.json"));
  EXPECT_GT(s["segments"].size(), 5u);
  EXPECT_FALSE(std::filesystem::exists(dir / "ws" / "metric")) << "align stops before the scale";
  // A missing input is bad input (exit code 3), as for scale.
  EXPECT_EQ(RunCli({"align", "--cloud", (dir / "missing.ply").string(), "--workspace", ws}).rc,
            ExitCode(ErrorKind::kBadInput));
}

// `synth --heights surveyed` draws the furniture from measured pieces (the scale corpus's table),
// `--heights generator` (the default) from the generator's own.
TEST(Cli, SynthHeightsSurveyedDrawsFromTheSurveyedTable) {
  test::TempDir dir;
  for (const std::string heights : {"generator", "surveyed"}) {
    const std::string out = (dir / heights).string();
    const auto r = RunCli({"synth", "--out", out, "--seed", "4", "--room-kind", "office", "--images", "1", "--width",
                           "64", "--height", "48", "--scan-spacing", "0.2", "--heights", heights, "--quiet"});
    ASSERT_EQ(r.rc, 0) << r.out;
    SynthConfig cfg;
    cfg.seed = 4;
    cfg.room_kind = RoomKind::kOffice;
    cfg.num_images = 1;
    if (heights == "surveyed") cfg.heights = SurveyedFurnitureHeights();
    const auto expected = GenerateScene(cfg).objects;
    const auto written = nlohmann::json::parse(std::ifstream(dir / heights / "truth.json"))["objects"];
    ASSERT_EQ(written.size(), expected.size()) << heights;
    int desks = 0;
    for (std::size_t i = 0; i < expected.size(); ++i)
      if (expected[i].cls == FurnitureClass::kDesk) {
        ++desks;
        EXPECT_DOUBLE_EQ(written[i]["top_height"].get<double>(), expected[i].top_height) << heights;
      }
    EXPECT_GE(desks, 2);
  }
  const auto bad = RunCli({"synth", "--out", (dir / "bad").string(), "--heights", "tables"});
  EXPECT_EQ(bad.rc, ExitCode(ErrorKind::kUsage));
  EXPECT_NE(bad.out.find("--heights"), std::string::npos) << bad.out;
}

TEST(Cli, UsageErrorsExitWith2) {
  EXPECT_EQ(RunCli({}).rc, ExitCode(ErrorKind::kUsage));
  EXPECT_EQ(RunCli({"no-such-command"}).rc, ExitCode(ErrorKind::kUsage));
  EXPECT_EQ(RunCli({"run", "--images", "a", "--video", "b"}).rc, ExitCode(ErrorKind::kUsage)) << "exclusive inputs";
  const auto r = RunCli({"run", "--workspace", "/tmp/x"});
  EXPECT_EQ(r.rc, ExitCode(ErrorKind::kUsage));
  EXPECT_NE(r.out.find("--images DIR or --video FILE"), std::string::npos) << r.out;
  const auto k = RunCli({"reconstruct", "--images", "/tmp", "--workspace", "/tmp/x", "--matcher", "retrieval",
                         "--retrieval-neighbours", "0"});
  EXPECT_EQ(k.rc, ExitCode(ErrorKind::kUsage));
  EXPECT_NE(k.out.find("--retrieval-neighbours must be"), std::string::npos) << k.out;
  for (const auto& [flag, value] : {std::pair{"--loop-neighbours", "-1"}, {"--mapper-leaf-images", "5"},
                                     {"--mapper-global-ba-ratio", "0.9"}, {"--dense-max-images", "2"},
                                     {"--max-keyframes", "2"}}) {
    const auto e = RunCli({"reconstruct", "--images", "/tmp", "--workspace", "/tmp/x", flag, value});
    EXPECT_EQ(e.rc, ExitCode(ErrorKind::kUsage)) << flag;
    EXPECT_NE(e.out.find(std::string(flag) + " must be"), std::string::npos) << e.out;
  }
  EXPECT_EQ(RunCli({"reconstruct", "--images", "/tmp", "--workspace", "/tmp/x", "--mapper", "global"}).rc,
            ExitCode(ErrorKind::kUsage));
}

TEST(Cli, BadInputExitsWith3AndNamesTheFile) {
  const auto r = RunCli({"run", "--images", "/no/such/folder", "--workspace", "/tmp/ws"});
  EXPECT_EQ(r.rc, ExitCode(ErrorKind::kBadInput));
  EXPECT_EQ(r.out, "metricsfm: bad input: /no/such/folder: not a folder of images\n");
}

TEST(Cli, ConvertModelAndCloud) {
  test::TempDir dir;
  Reconstruction m;
  Camera c = MakeCamera(CameraModelId::kSimpleRadial, 100, 80, 90);
  c.camera_id = 1;
  m.cameras[1] = c;
  Image im;
  im.image_id = 1;
  im.camera_id = 1;
  im.name = "a.png";
  im.points2D = {{Eigen::Vector2d(3, 4), 1}};
  m.images[1] = im;
  Point3D p;
  p.point3D_id = 1;
  p.xyz = {1, 2, 3};
  p.track = {{1, 0}};
  m.points3D[1] = p;
  WriteModel(m, dir / "bin", ModelFormat::kBinary);
  EXPECT_EQ(RunCli({"convert", "-i", (dir / "bin").string(), "-o", (dir / "txt").string(), "--format", "txt"}).rc, 0);
  EXPECT_EQ(ReadModel(dir / "txt", ModelFormat::kText), m);
  EXPECT_EQ(RunCli({"convert", "-i", (dir / "txt").string(), "-o", (dir / "points.ply").string()}).rc, 0);
  const PointCloud cloud = ReadPly(dir / "points.ply");
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_EQ(cloud.positions[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(cloud.FindField("track_length")->values[0], 1);
  EXPECT_EQ(RunCli({"convert", "-i", (dir / "points.ply").string(), "-o", (dir / "points.pcd").string()}).rc, 0);
  EXPECT_EQ(ReadPcd(dir / "points.pcd").size(), 1u);
  const auto info = RunCli({"info", "--model", (dir / "bin").string()});
  EXPECT_NE(info.out.find("points3D: 1"), std::string::npos) << info.out;
}

TEST(Cli, CorruptModelIsBadInput) {
  test::TempDir dir;
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin"}) std::ofstream(dir / f) << "xx";
  const auto r = RunCli({"info", "--model", dir.path().string()});
  EXPECT_EQ(r.rc, ExitCode(ErrorKind::kBadInput));
  EXPECT_NE(r.out.find("cameras.bin (byte 0): file ends in the middle of the camera count"), std::string::npos) << r.out;
}

TEST(Cli, MissingColmapIsBadInputOfTheFlag) {
  const auto r = RunCli({"info", "--colmap", "/nonexistent/colmap"});
  EXPECT_EQ(r.rc, ExitCode(ErrorKind::kBadInput));
  EXPECT_NE(r.out.find("--colmap: /nonexistent/colmap"), std::string::npos) << r.out;
}

// Issue #6: a scene without furniture is refused with its own exit code, and the aligned model
// is still written. The 11 fountain photos, reduced to 768 px so that the whole run takes seconds.
TEST(Cli, StrechaFountainIsRefusedAndTheAlignedModelWritten) {
  METRICSFM_REQUIRE_COLMAP();
  METRICSFM_REQUIRE_SHARED_DATA(strecha, "strecha_fountain_p11");
  test::TempDir dir;
  test::PrepareStrechaImages(strecha / "images", dir / "images", 11, 768);
  const std::string ws = (dir / "ws").string();
  const auto run = RunCli({"run", "--images", (dir / "images").string(), "--workspace", ws, "--quiet"});
  EXPECT_EQ(run.rc, 5) << run.out;
  EXPECT_NE(run.out.find("scale undetermined"), std::string::npos) << run.out;
  const auto transform = nlohmann::json::parse(std::ifstream(dir / "ws" / "metric" / "transform.json"));
  EXPECT_EQ(transform["status"], "undetermined");
  EXPECT_FALSE(transform["reason"].get<std::string>().empty());
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin", "fused.ply", "segments.ply"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "ws" / "metric" / "unscaled" / f)) << f;
  EXPECT_FALSE(std::filesystem::exists(dir / "ws" / "metric" / "fused.ply")) << "no metric files for a refused scale";
  const Reconstruction unscaled = ReadModel(dir / "ws" / "metric" / "unscaled");
  EXPECT_EQ(unscaled.images.size(), 11u);
}

// Three table tops at one height in a room with no ceiling: tables, counters or seats at three
// scales, nothing to choose. Refused with exit 5 naming --accept-best; with it, the best reading
// with "status": "ambiguous", its posterior and the alternatives, and the metric model written.
TEST(Cli, AcceptBestWritesAnAmbiguousScale) {
  PointCloud room = test::BoxRoomScan(Eigen::Vector3f(5, 4, 2.7f), 0.03f);
  PointCloud open;  // the ceiling removed
  for (const auto& p : room.positions)
    if (p.z() < 2.65f) open.positions.push_back(p);
  for (const Eigen::Vector2f c : {Eigen::Vector2f(1.2f, 1.0f), Eigen::Vector2f(3.5f, 1.0f), Eigen::Vector2f(2.4f, 3.0f)})
    for (float x = -0.6f; x <= 0.6f; x += 0.02f)
      for (float y = -0.35f; y <= 0.35f; y += 0.02f) open.positions.emplace_back(c.x() + x, c.y() + y, 0.74f);
  test::TempDir dir;
  WritePly(open, dir / "room.ply");
  const std::string ws = (dir / "ws").string();
  const auto refused = RunCli({"scale", "--cloud", (dir / "room.ply").string(), "--workspace", ws, "--quiet"});
  EXPECT_EQ(refused.rc, ExitCode(ErrorKind::kScaleUndetermined)) << refused.out;
  EXPECT_NE(refused.out.find("--accept-best"), std::string::npos) << refused.out;
  const auto best =
      RunCli({"scale", "--cloud", (dir / "room.ply").string(), "--workspace", ws, "--accept-best", "--quiet"});
  ASSERT_EQ(best.rc, 0) << best.out;
  EXPECT_NE(best.out.find("AMBIGUOUS"), std::string::npos) << best.out;
  const auto t = nlohmann::json::parse(std::ifstream(dir / "ws" / "metric" / "transform.json"));
  EXPECT_EQ(t["status"], "ambiguous");
  EXPECT_LT(t["posterior"].get<double>(), 0.6);
  EXPECT_FALSE(t["alternatives"].empty());
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "ws" / "metric" / "fused.ply"));
  // The report says so, and measure takes the ambiguous scale as a scale.
  std::ifstream html(dir / "ws" / "report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("ambiguous"), std::string::npos);
  EXPECT_EQ(RunCli({"measure", "--workspace", ws, "--quiet"}).rc, 0);
}

// Issue #15's confident wrong answer: the same frames with their factory calibration fixed read a
// 0.70 m desk as a bed top and gave -9.1 % with an interval excluding the truth, while the priors
// held the standards' tolerances. With the spreads of real pieces and heavy tails: +2.75 %, sigma
// 4.3 %, the interval holding the motion capture's scale. The estimator reads about +3 % here (these
// desks are 0.72 m, the prior's mean 0.74 m); the refinement's floor fit on this sparse floor (about
// 1 % of the cloud) moves that by about 0.5 % either way with details of the dense cloud (+2.51 and
// +3.49 % from clouds that differ only in the stereo's float rounding), hence 4 % and not 3.
TEST(Cli, TumFramesWithTheirFactoryCalibrationAreNotConfidentlyWrong) {
  METRICSFM_REQUIRE_COLMAP();
  METRICSFM_REQUIRE_SHARED_DATA(tum, "tum_fr3_long_office");
  test::TempDir dir;
  const std::string ws = (dir / "ws").string();
  const auto run = RunCli({"run", "--images", (tum / "rgb").string(), "--workspace", ws, "--camera-model", "PINHOLE",
                           "--camera-params", "535.4,539.2,320.1,247.6", "--fix-intrinsics", "--quiet"});
  ASSERT_EQ(run.rc, 0) << run.out;
  const auto transform = nlohmann::json::parse(std::ifstream(dir / "ws" / "metric" / "transform.json"));
  EXPECT_EQ(transform["status"], "ok");
  const auto eval = RunCli({"evaluate", "--model", ws + "/metric", "--reference-poses",
                            (tum / "groundtruth.txt").string(), "--out", (dir / "eval").string(), "--quiet"});
  ASSERT_EQ(eval.rc, 0) << eval.out;
  const auto e = nlohmann::json::parse(std::ifstream(dir / "eval" / "eval.json"));
  const double err = e["scale_error_pct"].get<double>();
  std::printf("TUM fr3 with the factory calibration: scale error %+.2f %%, %s\n", err,
              transform["explanation"].get<std::string>().c_str());
  EXPECT_LT(std::abs(err), 4.0);
  const double s = transform["scale"].get<double>(), truth = s / (1 + err / 100);
  EXPECT_LE(transform["scale_interval95"][0].get<double>(), truth);
  EXPECT_GE(transform["scale_interval95"][1].get<double>(), truth);
}

// Issue #6's real-data figure: the 17 TUM fr3 frames end to end, scored against the motion capture.
// The plain floor under the desks reconstructs sparsely (about 1 % of the cloud): the scale stage
// takes it as the floor because the cameras stand 1.66 m above it at the desks' scale. The whole
// pipeline is deterministic (one fusion thread), so this is one figure, not one draw: +0.37 % since
// the priors hold real spreads (17 Dec; +1.89 % with the standards' tolerances).
TEST(Cli, TumFramesEndToEndWithinThreePercentOfTheMotionCapture) {
  METRICSFM_REQUIRE_COLMAP();
  METRICSFM_REQUIRE_SHARED_DATA(tum, "tum_fr3_long_office");
  test::TempDir dir;
  const std::string ws = (dir / "ws").string();
  const auto run = RunCli({"run", "--images", (tum / "rgb").string(), "--workspace", ws, "--quiet"});
  ASSERT_EQ(run.rc, 0) << run.out;
  const auto transform = nlohmann::json::parse(std::ifstream(dir / "ws" / "metric" / "transform.json"));
  ASSERT_EQ(transform["warnings"].size(), 1u) << transform.dump();
  EXPECT_NE(transform["warnings"][0].get<std::string>().find("seen only in parts"), std::string::npos);
  const auto eval = RunCli({"evaluate", "--model", ws + "/metric", "--reference-poses",
                            (tum / "groundtruth.txt").string(), "--out", (dir / "eval").string(), "--quiet"});
  ASSERT_EQ(eval.rc, 0) << eval.out;
  const auto e = nlohmann::json::parse(std::ifstream(dir / "eval" / "eval.json"));
  std::printf("TUM fr3 end to end: scale error %+.2f %%, gravity error %.2f deg, %d poses matched\n",
              e["scale_error_pct"].get<double>(), e["gravity_error_deg"].get<double>(), e["matched_poses"].get<int>());
  EXPECT_EQ(e["matched_poses"].get<int>(), 17);
  EXPECT_LT(std::abs(e["scale_error_pct"].get<double>()), 3.0) << eval.out;
  // Up from the frames' vertical edges, kept by the refinement (issue #5's 0.5 degrees).
  EXPECT_LT(e["gravity_error_deg"].get<double>(), 0.5) << eval.out;
  const auto alignment = nlohmann::json::parse(std::ifstream(dir / "ws" / "aligned" / "alignment.json"));
  EXPECT_EQ(alignment["up_source"], "cameras+lines");
  EXPECT_GE(alignment["vertical_lines"]["lines"].get<int>(), 200);
  // Without the images' edges up comes from the cameras and planes; a named folder must exist.
  const auto planes = RunCli({"align", "--workspace", ws, "--no-image-lines", "--quiet"});
  ASSERT_EQ(planes.rc, 0) << planes.out;
  EXPECT_NE(planes.out.find("up from cameras+planes"), std::string::npos) << planes.out;
  const auto missing = RunCli({"align", "--workspace", ws, "--images", (dir / "no-such-folder").string(), "--quiet"});
  EXPECT_EQ(missing.rc, ExitCode(ErrorKind::kBadInput));
  EXPECT_NE(missing.out.find("no such image folder"), std::string::npos) << missing.out;
  // The metric interval holds the motion capture's scale.
  const double s = transform["scale"].get<double>(), truth = s / (1 + e["scale_error_pct"].get<double>() / 100);
  EXPECT_LE(transform["scale_interval95"][0].get<double>(), truth);
  EXPECT_GE(transform["scale_interval95"][1].get<double>(), truth);
}
