// The metricsfm program as the CLI tests run it.
#pragma once

#include <string>
#include <vector>

namespace metricsfm::test {

struct CliResult {
  int rc = 0;
  std::string out;  // stdout and stderr, line by line
};

// Runs the built metricsfm (METRICSFM_BINARY) with `args`.
CliResult RunCli(std::vector<std::string> args);

}  // namespace metricsfm::test
