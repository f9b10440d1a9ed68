#include "support/cli.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "metricsfm/pipeline/colmap_runner.hpp"
#include "support/test_util.hpp"

namespace metricsfm::test {

CliResult RunCli(std::vector<std::string> args) {
  args.insert(args.begin(), METRICSFM_BINARY);
  CliResult r;
  r.rc = RunProcess(args, {}, [&](const std::string& l) { r.out += l + "\n"; });
  return r;
}

bool RunCliKilledWhen(std::vector<std::string> args, const std::function<bool()>& kill_when) {
  args.insert(args.begin(), METRICSFM_BINARY);
  const pid_t pid = SpawnQuietly(args);
  if (pid < 0) return false;
  for (;;) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    if (kill_when()) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace metricsfm::test
