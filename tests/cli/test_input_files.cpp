// Photos and videos as users have them: an iPhone's HEIC photos and HEVC .mov video, reconstructed
// like their JPEG and MP4 twins, and file names that COLMAP's own files cannot hold (a leading
// space, a newline), which must still reach the dense model.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "metricsfm/ingest.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "support/cli.hpp"
#include "support/test_util.hpp"

namespace fs = std::filesystem;
using namespace metricsfm;
using test::RunCli;

namespace {

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// The demo room's scene (synth seed 1, preset demo: 30 images): the one the cli_demo fixture made
// and reconstructed from JPEG, else generated here.
fs::path DemoScene(const test::TempDir& dir) {
  if (const char* e = std::getenv("METRICSFM_CLI_SHARED"); e && fs::exists(fs::path(e) / "scene" / "truth.json"))
    return fs::path(e) / "scene";
  const fs::path scene = dir / "scene";
  EXPECT_EQ(RunCli({"synth", "--out", scene.string(), "--seed", "1", "--preset", "demo", "--quiet"}).rc, 0);
  return scene;
}

// The fixture's JPEG run of the same room, when there is one.
fs::path DemoWorkspace() {
  const char* e = std::getenv("METRICSFM_CLI_SHARED");
  return e && fs::exists(fs::path(e) / "ws" / "metric" / "transform.json") ? fs::path(e) / "ws" : fs::path();
}

std::vector<fs::path> Images(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST(InputFiles, HeicPhotosReconstructLikeTheirJpegTwins) {
  METRICSFM_REQUIRE_COLMAP();
  METRICSFM_REQUIRE_TOOL("heif-enc", "libheif-examples");
  test::TempDir dir;
  const fs::path scene = DemoScene(dir), heic = dir / "heic";
  fs::create_directories(heic);
  for (const auto& jpg : Images(scene / "images"))
    ASSERT_EQ(test::RunTool({"heif-enc", "-q", "90", "-o", (heic / jpg.filename().replace_extension(".heic")).string(),
                             jpg.string()}), 0) << jpg;
  const fs::path ws = dir / "ws";
  const auto run = RunCli({"run", "--images", heic.string(), "-w", ws.string(), "--quiet"});
  ASSERT_EQ(run.rc, 0) << run.out;
  EXPECT_NE(run.out.find("30 of 30 images registered"), std::string::npos) << run.out;
  const auto ingest = ReadJson(ws / "ingest.json");
  EXPECT_EQ(ingest["images"][0]["name"], "img_0000.heic") << "the user's name is kept";
  EXPECT_EQ(ingest["images"][0]["file"], "img_0000.heic.jpg");

  const auto eval = RunCli({"evaluate", "-w", ws.string(), "--reference", (scene / "scan.ply").string(),
                            "--reference-poses", (scene / "truth.json").string(), "--quiet"});
  ASSERT_EQ(eval.rc, 0) << eval.out;
  const auto e = ReadJson(ws / "eval" / "eval.json");
  const double heic_scale = ReadJson(ws / "metric" / "transform.json")["scale"].get<double>();
  std::printf("HEIC demo room: scale %.6f, scale error %+.2f %%\n", heic_scale, e["scale_error_pct"].get<double>());
  // The JPEG twin's bound (CliUsage.RunThenEvaluateAGeneratedRoom).
  EXPECT_LT(std::abs(e["scale_error_pct"].get<double>()), 1.5) << eval.out;
  EXPECT_LT(e["gravity_error_deg"].get<double>(), 1.0) << eval.out;
  if (const fs::path jpeg_ws = DemoWorkspace(); !jpeg_ws.empty()) {
    const auto t = ReadJson(jpeg_ws / "metric" / "transform.json");
    const double jpeg_scale = t["scale"].get<double>(), sigma = t["scale_sigma"].get<double>();
    std::printf("JPEG twin: scale %.6f (sigma %.4f): ratio %.4f\n", jpeg_scale, sigma, heic_scale / jpeg_scale);
    EXPECT_LT(std::abs(heic_scale / jpeg_scale - 1), 2 * sigma / jpeg_scale) << "within twice the JPEG run's sigma";
  }
}

TEST(InputFiles, HevcMovVideoReconstructsLikeItsMp4Twin) {
  METRICSFM_REQUIRE_COLMAP();
  METRICSFM_REQUIRE_TOOL("ffmpeg", "ffmpeg");
  test::TempDir dir;
  const std::string scene = (dir / "scene").string();
  ASSERT_EQ(RunCli({"synth", "--out", scene, "--seed", "3", "--preset", "video", "--images", "90", "--quiet"}).rc, 0);
  // As an iPhone writes it: HEVC in a QuickTime container, tagged hvc1.
  const fs::path mov = dir / "IMG_0042.MOV";
  ASSERT_EQ(test::RunTool({"ffmpeg", "-nostdin", "-loglevel", "error", "-i", scene + "/video.mp4", "-c:v", "libx265",
                           "-x265-params", "log-level=error", "-crf", "20", "-pix_fmt", "yuv420p", "-tag:v", "hvc1",
                           "-f", "mov", mov.string()}), 0);
  const VideoSummary mp4 = ExtractKeyframes(scene + "/video.mp4", dir / "mp4_frames");
  const auto run = RunCli({"reconstruct", "--video", mov.string(), "--workspace", (dir / "ws").string(), "--quiet"});
  ASSERT_EQ(run.rc, 0) << run.out;
  std::size_t frames = 0;
  for (const auto& f : fs::directory_iterator(dir / "ws" / "frames")) frames += f.is_regular_file();
  std::printf("keyframes: %zu from the HEVC .mov, %d from the MP4 twin\n", frames, mp4.keyframes);
  EXPECT_LE(std::abs(static_cast<int>(frames) - mp4.keyframes), std::max(1, mp4.keyframes / 10));
  const auto report = ReadJson(dir / "ws" / "report.json");
  EXPECT_EQ(report["stages"]["video"]["frames"].get<double>(), 90.0) << "every frame decoded";
  // The MP4 twin's bounds (CliUsage.RunFromAVideo).
  const Reconstruction m = ReadModel(dir / "ws" / "sparse" / "0");
  EXPECT_GE(double(m.images.size()), 0.8 * double(frames));
  EXPECT_TRUE(fs::is_regular_file(dir / "ws" / "dense" / "fused.ply"));
}

// Row 3 of the hardening issue: every stage passed, then stereo fusion aborted on these names.
TEST(InputFiles, NamesWithSpacesAndNewlinesReachTheDenseModel) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  const fs::path scene = DemoScene(dir), photos = dir / "photos";
  fs::create_directories(photos);
  std::vector<std::string> names;
  int i = 0;
  for (const auto& jpg : Images(scene / "images")) {
    const std::string stem = jpg.stem().string();
    const std::string name = i % 3 == 0 ? " " + stem + ".jpg" : i % 3 == 1 ? stem + "\nx.jpg" : stem + " K\xc3\xbc" "che.jpg";
    fs::copy_file(jpg, photos / name);
    names.push_back(name);
    ++i;
  }
  std::sort(names.begin(), names.end());
  const fs::path ws = dir / "ws";
  const auto r = RunCli({"reconstruct", "--images", photos.string(), "-w", ws.string(), "--quiet"});
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_GT(fs::file_size(ws / "dense" / "fused.ply"), 100000u);
  const auto ingest = ReadJson(ws / "ingest.json");
  ASSERT_EQ(ingest["images"].size(), names.size());
  for (std::size_t k = 0; k < names.size(); ++k) EXPECT_EQ(ingest["images"][k]["name"], names[k]) << "the user's names";
  for (const auto& [id, im] : ReadModel(ws / "sparse" / "0").images) {
    EXPECT_EQ(im.name, SafeImageName(im.name)) << "COLMAP sees safe names only";
    EXPECT_TRUE(fs::is_symlink(ws / "image_links" / im.name)) << im.name;
  }
  EXPECT_EQ(Images(photos).size(), names.size()) << "the user's folder is as it was";
  // A second run resumes every stage: the names are stable.
  const auto again = RunCli({"reconstruct", "--images", photos.string(), "-w", ws.string()});
  ASSERT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("resumed"), std::string::npos) << again.out;
}
