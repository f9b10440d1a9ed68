// What a careful user (or an attacker) feeds in: each case ends with its documented exit code and
// a one-line message naming the flag or the folder, never a signal, and nothing of theirs lost.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <fstream>

#include "metricsfm/io/point_cloud.hpp"
#include "support/cli.hpp"
#include "support/test_util.hpp"

namespace fs = std::filesystem;
using namespace metricsfm;
using test::RunCli;

namespace {

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A tiny generated room (a few images and its scan): enough input for every command to start.
fs::path TinyScene(const fs::path& dir) {
  const fs::path scene = dir / "scene";
  const auto r = RunCli({"synth", "--out", scene.string(), "--seed", "3", "--images", "3", "--width", "160", "--height",
                         "120", "--quiet"});
  EXPECT_EQ(r.rc, 0) << r.out;
  return scene;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(Hardening, ThreadCountsOutOfRangeAreUsageErrors) {
  test::TempDir tmp;
  const fs::path scene = TinyScene(tmp.path());
  for (const char* j : {"100000", "-1"}) {
    const auto r = RunCli({"reconstruct", "--images", (scene / "images").string(), "-w", (tmp / "ws").string(), "-j", j});
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_TRUE(Has(r.out, "--threads must be 0 (all cores) to 256 (got " + std::string(j) + ")")) << r.out;
  }
  EXPECT_FALSE(fs::exists(tmp / "ws")) << "a usage error writes nothing";
  const auto abc = RunCli({"reconstruct", "--images", (scene / "images").string(), "-w", (tmp / "ws").string(), "-j", "abc"});
  EXPECT_EQ(abc.rc, 2) << abc.out;
  EXPECT_TRUE(Has(abc.out, "--threads")) << abc.out;
}

TEST(Hardening, NotANumberAndInvertedRangesAreRefused) {
  test::TempDir tmp;
  const fs::path scene = TinyScene(tmp.path());
  const std::string images = (scene / "images").string(), ws = (tmp / "ws").string();
  auto r = RunCli({"reconstruct", "--images", images, "-w", ws, "--sift-contrast", "nan"});
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(Has(r.out, "--sift-contrast must be 0.001 to 0.2 (got nan)")) << r.out;
  r = RunCli({"evaluate", "--cloud", (scene / "scan.ply").string(), "--reference", (scene / "scan.ply").string(),
              "--reference-unit", "nan", "--out", (tmp / "e").string()});
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(Has(r.out, "--reference-unit must be")) << r.out;
  r = RunCli({"evaluate", "--cloud", (scene / "scan.ply").string(), "--reference", (scene / "scan.ply").string(),
              "--reference-unit", "1e300", "--out", (tmp / "e").string()});
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(Has(r.out, "--reference-unit must be 1e-06 to 1e+06 (got 1e+300)")) << r.out;
  r = RunCli({"synth", "--out", (tmp / "s1").string(), "--k1", "nan"});
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(Has(r.out, "--k1 must be")) << r.out;
  r = RunCli({"synth", "--out", (tmp / "s2").string(), "--room-min", "10", "--room-max", "3"});
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(Has(r.out, "--room-min (10) must be less than --room-max (3)")) << r.out;
  r = RunCli({"synth", "--out", (tmp / "s3").string(), "--images", "0"});
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(Has(r.out, "--images must be 1 to 100000 (got 0)")) << r.out;
  for (const char* d : {"s1", "s2", "s3", "e"}) EXPECT_FALSE(fs::exists(tmp / d)) << d;
}

TEST(Hardening, ImplausibleCameraParametersAreBadInput) {
  test::TempDir tmp;
  const fs::path scene = TinyScene(tmp.path());
  const auto r = RunCli({"reconstruct", "--images", (scene / "images").string(), "-w", (tmp / "ws").string(),
                         "--camera-model", "PINHOLE", "--camera-params", "1e308,1e308,80,60", "--quiet"});
  EXPECT_EQ(r.rc, 3) << r.out;
  EXPECT_TRUE(Has(r.out, "--camera-params: focal length")) << r.out;
  EXPECT_TRUE(Has(r.out, "px is implausible for 160 x 120 images (expected 16 to 16000 px)")) << r.out;
  EXPECT_FALSE(fs::exists(tmp / "ws" / "database.db")) << "refused before the features";
}

TEST(Hardening, AFolderThatIsNotAWorkspaceIsNeverWrittenInto) {
  test::TempDir tmp;
  const fs::path scene = TinyScene(tmp.path());
  const fs::path mine = tmp / "my_project";
  fs::create_directories(mine);
  { std::ofstream(mine / "database.db") << "my own database"; }
  { std::ofstream(mine / "report.json") << "{\"mine\": true}"; }
  for (bool force : {false, true}) {
    std::vector<std::string> args = {"run", "--images", (scene / "images").string(), "-w", mine.string(), "--quiet"};
    if (force) args.push_back("--force");
    const auto r = RunCli(args);
    EXPECT_EQ(r.rc, 3) << r.out;
    EXPECT_TRUE(Has(r.out, mine.string() + ": an existing folder that is not a metricsfm workspace")) << r.out;
  }
  const auto align = RunCli({"align", "--cloud", (scene / "scan.ply").string(), "-w", mine.string(), "--quiet"});
  EXPECT_EQ(align.rc, 3) << align.out;
  EXPECT_EQ(ReadText(mine / "database.db"), "my own database");
  EXPECT_EQ(ReadText(mine / "report.json"), "{\"mine\": true}");
  EXPECT_EQ(std::distance(fs::directory_iterator(mine), fs::directory_iterator()), 2) << "nothing added";
  // A workspace of an older metricsfm (no marker: `scale --cloud` wrote report.json and aligned/) is ours.
  const fs::path older = tmp / "older";
  fs::create_directories(older / "aligned");
  { std::ofstream(older / "report.json") << R"({"stages": {"align": {"seconds": 1}}, "warnings": []})"; }
  const auto reuse = RunCli({"align", "--cloud", (scene / "scan.ply").string(), "-w", older.string(), "--quiet"});
  EXPECT_EQ(reuse.rc, 0) << reuse.out;
  EXPECT_TRUE(fs::exists(older / ".metricsfm-workspace"));
  // A new folder, or an empty one, becomes a workspace with its marker.
  fs::create_directories(tmp / "empty");
  const auto ok = RunCli({"align", "--cloud", (scene / "scan.ply").string(), "-w", (tmp / "empty").string(), "--quiet"});
  EXPECT_EQ(ok.rc, 0) << ok.out;
  EXPECT_TRUE(fs::exists(tmp / "empty" / ".metricsfm-workspace"));
  const auto again = RunCli({"align", "--cloud", (scene / "scan.ply").string(), "-w", (tmp / "empty").string(), "--quiet"});
  EXPECT_EQ(again.rc, 0) << again.out;
  EXPECT_TRUE(Has(again.out, "(resumed)")) << again.out;
}

TEST(Hardening, ASecondWriterIsRefusedAtOnce) {
  test::TempDir tmp;
  const fs::path scene = TinyScene(tmp.path());
  const fs::path ws = tmp / "ws";
  const auto first = RunCli({"align", "--cloud", (scene / "scan.ply").string(), "-w", ws.string(), "--quiet"});
  ASSERT_EQ(first.rc, 0) << first.out;
  // Another process (here the test) writes the workspace: it holds WS/.lock.
  const int fd = ::open((ws / ".lock").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const auto second = RunCli({"scale", "-w", ws.string(), "--cloud", (scene / "scan.ply").string(), "--quiet"});
  EXPECT_EQ(second.rc, 8) << second.out;
  EXPECT_TRUE(Has(second.out, "another metricsfm command is writing this workspace")) << second.out;
  // Readers need no lock: scoring into another folder works meanwhile.
  const auto reader = RunCli({"evaluate", "-w", ws.string(), "--cloud", (scene / "scan.ply").string(), "--reference",
                              (scene / "scan.ply").string(), "--initial", "identity", "--out", (tmp / "eval").string(), "--quiet"});
  EXPECT_EQ(reader.rc, 0) << reader.out;
  ::close(fd);  // the lock goes with the holder
  const auto third = RunCli({"align", "--cloud", (scene / "scan.ply").string(), "-w", ws.string(), "--quiet"});
  EXPECT_EQ(third.rc, 0) << third.out;
}

// Two findings of the CLI fuzzer (docs/benchmarks.md): a path the system refuses escaped as an
// internal error, and a --colmap naming no program was reported as the machine's fault.
TEST(Hardening, PathsTheSystemRefusesAndAWrongColmapAreBadInput) {
  test::TempDir tmp;
  const std::string too_long = (tmp / std::string(300, 'a')).string();
  const auto r = RunCli({"scale", "--model", too_long, "--quiet"});
  EXPECT_EQ(r.rc, 3) << r.out;
  EXPECT_TRUE(Has(r.out, "File name too long")) << r.out;
  EXPECT_FALSE(Has(r.out, "internal error")) << r.out;
  std::ofstream(tmp / "not-colmap") << "#!/bin/sh\n";
  const auto c = RunCli({"info", "--colmap", (tmp / "not-colmap").string()});
  EXPECT_EQ(c.rc, 3) << c.out;
  EXPECT_TRUE(Has(c.out, "--colmap")) << c.out;
  EXPECT_TRUE(Has(c.out, "is not an executable colmap program")) << c.out;
}
