// Helpers shared by the test executables.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "metricsfm/error.hpp"

namespace metricsfm::test {

// A fresh folder under the system temp dir, removed when the test ends (kept when
// METRICSFM_KEEP_TEST_DIRS is set, for debugging).
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "metricsfm";
    for (auto& c : name)
      if (c == '/') c = '_';
    path_ = std::filesystem::temp_directory_path() /
            ("metricsfm-test-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    if (!std::getenv("METRICSFM_KEEP_TEST_DIRS")) std::filesystem::remove_all(path_);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& s) const { return path_ / s; }

 private:
  std::filesystem::path path_;
};

// Runs f, which must throw metricsfm::Error of `kind`; returns its message ("" and a test
// failure when it does not throw).
inline std::string ErrorMessage(const std::function<void()>& f, ErrorKind kind = ErrorKind::kBadInput) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

// ../shared/data/<name> beside the repository, or empty when absent.
inline std::filesystem::path SharedData(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(METRICSFM_SOURCE_DIR) / ".." / "shared" / "data" / name;
  return std::filesystem::exists(p) ? std::filesystem::canonical(p) : std::filesystem::path();
}

#define METRICSFM_REQUIRE_SHARED_DATA(var, name)                                              \
  const std::filesystem::path var = ::metricsfm::test::SharedData(name);                     \
  if (var.empty()) GTEST_SKIP() << "../shared/data/" name " is absent: real-data test skipped"

// True when a colmap binary is on PATH (or METRICSFM_COLMAP).
bool ColmapAvailable();

// True when the environment variable CI is "true" (as CI services set it): there a missing tool is
// a broken setup, not a reason to skip.
bool RunningInCi();

// True when `program` is found on PATH.
bool ToolAvailable(const std::string& program);
// Starts argv (argv[0] looked up on PATH) with stdout and stderr to /dev/null; its pid, or -1.
pid_t SpawnQuietly(const std::vector<std::string>& argv);
// Runs argv (argv[0] looked up on PATH) with its output discarded; its exit status, or -1 when it
// could not start or ended by a signal.
int RunTool(const std::vector<std::string>& argv);

// Tests that need a Debian tool (heif-enc, ffmpeg): skipped with a message where it is missing,
// failed under CI=true, where tools/setup.sh installed it.
#define METRICSFM_REQUIRE_TOOL(program, package)                                                                 if (!::metricsfm::test::ToolAvailable(program)) {                                                                if (::metricsfm::test::RunningInCi()) FAIL() << program " not installed, and CI=true: run tools/setup.sh";     GTEST_SKIP() << program " not installed (Debian package " package "): run tools/setup.sh";                   }

// The first n Strecha images (0000.jpg, ...) of `src` resized to `width` pixels, as PNG in `dst`:
// the real photos at a size a test can reconstruct in seconds.
void PrepareStrechaImages(const std::filesystem::path& src, const std::filesystem::path& dst, int n, int width);

// Tests that run colmap: skipped with a message where it is missing, failed under CI=true.
#define METRICSFM_REQUIRE_COLMAP()                                                                   \
  if (!::metricsfm::test::ColmapAvailable()) {                                                       \
    if (::metricsfm::test::RunningInCi()) FAIL() << "colmap not installed, and CI=true: run tools/setup.sh"; \
    GTEST_SKIP() << "colmap not installed: run tools/setup.sh (under CI=true this test fails)";    \
  }

}  // namespace metricsfm::test
