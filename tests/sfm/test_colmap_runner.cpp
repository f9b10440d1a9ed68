#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include "metricsfm/error.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;

namespace {
std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Sets an environment variable (nullptr: unsets it) for a scope.
class EnvOverride {
 public:
  EnvOverride(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) setenv(name, value, 1);
    else unsetenv(name);
  }
  ~EnvOverride() {
    if (old_) setenv(name_.c_str(), old_->c_str(), 1);
    else unsetenv(name_.c_str());
  }

 private:
  std::string name_;
  std::optional<std::string> old_;
};

void NeedsColmap(bool& reached) {
  METRICSFM_REQUIRE_COLMAP();
  reached = true;
}

}  // namespace

// With colmap missing, a test that needs it is skipped on a developer's machine but fails under
// CI=true, where a missing tool means the setup is broken.
TEST(RequireColmap, SkipsWhereMissingButFailsUnderCi) {
  const EnvOverride colmap("METRICSFM_COLMAP", "/nonexistent/colmap");
  ASSERT_FALSE(test::ColmapAvailable());
  for (const char* ci : {"true", "false", static_cast<const char*>(nullptr)}) {
    const EnvOverride env("CI", ci);
    ::testing::TestPartResultArray results;
    bool reached = false;
    {
      const ::testing::ScopedFakeTestPartResultReporter reporter(
          ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
      NeedsColmap(reached);
    }
    const bool in_ci = ci && std::string(ci) == "true";
    EXPECT_FALSE(reached) << (ci ? ci : "CI unset");
    ASSERT_EQ(results.size(), 1) << (ci ? ci : "CI unset");
    const auto& r = results.GetTestPartResult(0);
    EXPECT_EQ(r.type(), in_ci ? ::testing::TestPartResult::kFatalFailure : ::testing::TestPartResult::kSkip);
    EXPECT_NE(std::string(r.message()).find("colmap not installed"), std::string::npos) << r.message();
  }
}

TEST(ColmapBanner, ParsesVersionAndCuda) {
  const auto a = ParseColmapBanner(
      "COLMAP 3.8 -- Structure-from-Motion and Multi-View Stereo\n              (Commit Unknown on Unknown without CUDA)\n");
  EXPECT_EQ(a.version, "3.8");
  EXPECT_FALSE(a.has_cuda);
  const auto b = ParseColmapBanner("COLMAP 3.9.1 -- Structure-from-Motion\n (Commit 123 on 2024-01-01 with CUDA)\n");
  EXPECT_EQ(b.version, "3.9.1");
  EXPECT_TRUE(b.has_cuda);
  EXPECT_TRUE(ParseColmapBanner("bash: colmap: not found").version.empty());
}

// A --colmap path is the user's input (bad input naming the flag); $METRICSFM_COLMAP and PATH are
// the machine's setup (external tool).
TEST(ColmapRunner, ExplicitBinaryThatDoesNotExist) {
  try {
    ColmapRunner r("/tmp", "/nonexistent/colmap");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(e.what()).find("--colmap: /nonexistent/colmap is not an executable colmap program"),
              std::string::npos) << e.what();
  }
  ::setenv("METRICSFM_COLMAP", "/nonexistent/colmap", 1);
  try {
    ColmapRunner r("/tmp", "");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kExternalTool);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/colmap (from METRICSFM_COLMAP)"), std::string::npos) << e.what();
  }
  ::unsetenv("METRICSFM_COLMAP");
}

TEST(ColmapRunner, NotAColmapBinary) {
  try {
    ColmapRunner r("/tmp", "/bin/true");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(e.what()).find("does not print a COLMAP version"), std::string::npos) << e.what();
  }
}

TEST(ColmapRunner, FindsColmapAndLogsTheCommandLine) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  const ColmapRunner r(dir / "log");
  EXPECT_FALSE(r.info().version.empty());
  r.Run("create", "database_creator", {"--database_path", (dir / "my db.db").string()});
  const std::string log = ReadAll(dir / "log" / "create.log");
  EXPECT_NE(log.find("# command: QT_QPA_PLATFORM=offscreen"), std::string::npos) << log;
  EXPECT_NE(log.find("database_creator --database_path '"), std::string::npos) << "paths with spaces are quoted: " << log;
  EXPECT_NE(log.find("# exit status: 0"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "my db.db"));
}

TEST(ColmapRunner, FailureNamesStepAndQuotesColmapsLastLines) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  const ColmapRunner r(dir / "log");
  try {
    r.Run("mapping", "mapper", {"--database_path", (dir / "none.db").string(), "--image_path", dir.path().string(),
                                "--output_path", (dir / "nowhere").string()});
    FAIL();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.kind(), ErrorKind::kExternalTool);
    EXPECT_EQ(msg.rfind("step 'mapping': colmap mapper failed with exit status", 0), 0u) << msg;
    EXPECT_NE(msg.find("mapping.log"), std::string::npos);
    // COLMAP's own complaint is quoted (it says the output path is not a directory).
    EXPECT_NE(msg.find("\n    "), std::string::npos) << msg;
  }
}

TEST(RunProcess, CapturesLinesAndExitStatus) {
  test::TempDir dir;
  std::vector<std::string> lines;
  const int rc = RunProcess({"/bin/sh", "-c", "echo one; echo two >&2; printf three; exit 3"}, dir / "p.log",
                            [&](const std::string& l) { lines.push_back(l); }, {"METRICSFM_TEST_VAR=x"});
  EXPECT_EQ(rc, 3);
  EXPECT_EQ(lines, (std::vector<std::string>{"one", "two", "three"}));
  EXPECT_EQ(ReadAll(dir / "p.log"), "one\ntwo\nthree\n");
}

TEST(RunProcess, PassesExtraEnvironment) {
  std::string out;
  RunProcess({"/bin/sh", "-c", "echo $QT_QPA_PLATFORM"}, {}, [&](const std::string& l) { out = l; },
             {"QT_QPA_PLATFORM=offscreen"});
  EXPECT_EQ(out, "offscreen");
}

TEST(RunProcess, CtrlCStopsTheChildAndRaisesInterrupted) {
  const auto start = std::chrono::steady_clock::now();
  std::thread ctrl_c([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(::getpid(), SIGINT);
  });
  try {
    RunProcess({"/bin/sleep", "30"}, {}, nullptr);
    ctrl_c.join();
    FAIL() << "sleep was not interrupted";
  } catch (const Error& e) {
    ctrl_c.join();
    EXPECT_EQ(e.kind(), ErrorKind::kInterrupted);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
}
