#include "support/test_util.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"

namespace metricsfm::test {

bool ColmapAvailable() {
  try {
    ColmapRunner::Locate("");
    return true;
  } catch (const Error&) {
    return false;
  }
}

bool ToolAvailable(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    if (!dir.empty() && ::access((dir + "/" + program).c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

pid_t SpawnQuietly(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return err == 0 ? pid : -1;
}

int RunTool(const std::vector<std::string>& argv) {
  const pid_t pid = SpawnQuietly(argv);
  if (pid < 0) return -1;
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

bool RunningInCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

void PrepareStrechaImages(const std::filesystem::path& src, const std::filesystem::path& dst, int n, int width) {
  std::filesystem::create_directories(dst);
  for (int i = 0; i < n; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.jpg", i);
    const cv::Mat img = cv::imread((src / name).string());
    if (img.empty()) throw Error(ErrorKind::kBadInput, (src / name).string() + ": not readable");
    const double scale = static_cast<double>(width) / img.cols;
    cv::Mat small;
    cv::resize(img, small, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::imwrite((dst / (std::string(name, 4) + ".png")).string(), small);
  }
}

}  // namespace metricsfm::test
