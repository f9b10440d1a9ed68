#include "support/demo_room.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace metricsfm::test {
namespace {

nlohmann::json ReadSteps(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

fs::path SharedRoot() {
  if (const char* e = std::getenv("METRICSFM_CLI_SHARED"); e && *e) return e;
  // Run by hand: one folder per process, removed when it exits.
  static const struct Owned {
    fs::path path = fs::temp_directory_path() / ("metricsfm-test-cli-shared-" + std::to_string(::getpid()));
    ~Owned() {
      if (!std::getenv("METRICSFM_KEEP_TEST_DIRS")) fs::remove_all(path);
    }
  } owned;
  return owned.path;
}

CliResult Recorded(const nlohmann::json& steps, const char* name) {
  return {steps[name]["rc"].get<int>(), steps[name]["out"].get<std::string>()};
}

nlohmann::json BuildDemo(const fs::path& root) {
  nlohmann::json steps;
  auto record = [&](const char* name, const CliResult& r) { steps[name] = {{"rc", r.rc}, {"out", r.out}}; };
  const std::string scene = (root / "scene").string(), ws = (root / "ws").string();
  record("synth", RunCli({"synth", "--out", scene, "--seed", "1", "--preset", "demo", "--quiet"}));
  record("reconstruct", RunCli({"reconstruct", "--images", scene + "/images", "--workspace", ws, "--quiet"}));
  steps["metric_after_reconstruct"] = fs::exists(root / "ws" / "metric");
  record("run", RunCli({"run", "--images", scene + "/images", "--workspace", ws, "--quiet"}));
  std::ofstream(root / "steps.json.tmp") << steps.dump(1);
  fs::rename(root / "steps.json.tmp", root / "steps.json");
  return steps;
}

}  // namespace

const Demo& SharedDemo() {
  static const Demo demo = [] {
    const fs::path root = SharedRoot();
    fs::create_directories(root);
    // Test processes started together: the first builds, the others wait for its steps.json.
    const int lock = ::open((root / ".lock").c_str(), O_CREAT | O_RDWR, 0644);
    ::flock(lock, LOCK_EX);
    const nlohmann::json steps = fs::exists(root / "steps.json") ? ReadSteps(root / "steps.json") : BuildDemo(root);
    ::flock(lock, LOCK_UN);
    ::close(lock);
    Demo d{root / "scene", root / "ws", {}, {}, false};
    d.reconstruct = Recorded(steps, "reconstruct");
    d.run = Recorded(steps, "run");
    d.metric_after_reconstruct = steps["metric_after_reconstruct"].get<bool>();
    return d;
  }();
  return demo;
}

}  // namespace metricsfm::test
