// A run killed with SIGKILL (no handler runs, nothing is cleaned) during the dense stereo, then
// run again: the result is byte for byte the uninterrupted run's (the cli_demo fixture's).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "support/cli.hpp"
#include "support/test_util.hpp"

namespace fs = std::filesystem;
using namespace metricsfm;
using test::RunCli;

namespace {

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::size_t CountFiles(const fs::path& dir, const std::string& suffix) {
  std::error_code ec;
  std::size_t n = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    n += name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  }
  return n;
}

}  // namespace

TEST(Resume, SigkillDuringDenseStereoThenRerunGivesTheUninterruptedModel) {
  METRICSFM_REQUIRE_COLMAP();
  const char* shared = std::getenv("METRICSFM_CLI_SHARED");
  if (!shared || !fs::exists(fs::path(shared) / "ws" / "dense" / "fused.ply"))
    GTEST_SKIP() << "needs the cli_demo fixture's reconstructed demo room (run through ctest)";
  const fs::path demo_ws = fs::path(shared) / "ws", scene = fs::path(shared) / "scene";
  test::TempDir dir;
  // The demo's workspace without its dense model: the sparse stages resume, the dense one runs.
  const fs::path ws = dir / "ws";
  fs::copy(demo_ws, ws, fs::copy_options::recursive | fs::copy_options::copy_symlinks);
  for (const char* p : {"dense", "aligned", "metric", "eval"}) fs::remove_all(ws / p);
  for (const char* s : {"dense", "align", "scale", "evaluate"}) fs::remove(ws / "state" / (std::string(s) + ".json"));
  fs::remove(ws / ".lock");

  const std::vector<std::string> args = {"reconstruct", "--images", (scene / "images").string(), "-w", ws.string()};
  const fs::path depth_maps = ws / "dense.tmp" / "stereo" / "depth_maps";
  std::size_t at_kill = 0;
  const bool killed = test::RunCliKilledWhen(args, [&] {
    at_kill = CountFiles(depth_maps, ".photometric.bin");
    return at_kill >= 3;  // a few of the 30 views done, the rest still to come
  });
  ASSERT_TRUE(killed) << "the run ended before three depth maps were written";
  std::printf("killed with %zu of 30 photometric depth maps written\n", at_kill);
  EXPECT_TRUE(fs::exists(ws / "dense.tmp")) << "SIGKILL leaves the stage's temporary folder";
  EXPECT_FALSE(fs::exists(ws / "dense")) << "no dense model before the stage completes";

  const auto again = RunCli(args);
  ASSERT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("resumed"), std::string::npos) << again.out;
  EXPECT_FALSE(fs::exists(ws / "dense.tmp")) << "the killed run's leftovers are cleared";
  const std::string fused = Bytes(ws / "dense" / "fused.ply"), reference = Bytes(demo_ws / "dense" / "fused.ply");
  ASSERT_GT(reference.size(), 1000000u);
  EXPECT_TRUE(fused == reference) << "fused.ply differs from the uninterrupted run's (" << fused.size() << " against "
                                  << reference.size() << " bytes)";
}
