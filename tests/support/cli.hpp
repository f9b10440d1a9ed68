// The metricsfm program as the CLI tests run it.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace metricsfm::test {

struct CliResult {
  int rc = 0;
  std::string out;  // stdout and stderr, line by line
};

// Runs the built metricsfm (METRICSFM_BINARY) with `args`.
CliResult RunCli(std::vector<std::string> args);

// Runs metricsfm with `args` (output discarded), polling `kill_when` every 20 ms: when it turns
// true the process gets SIGKILL. True when it was killed, false when it ended first.
bool RunCliKilledWhen(std::vector<std::string> args, const std::function<bool()>& kill_when);

}  // namespace metricsfm::test
