#include "support/cli.hpp"

#include "metricsfm/pipeline/colmap_runner.hpp"

namespace metricsfm::test {

CliResult RunCli(std::vector<std::string> args) {
  args.insert(args.begin(), METRICSFM_BINARY);
  CliResult r;
  r.rc = RunProcess(args, {}, [&](const std::string& l) { r.out += l + "\n"; });
  return r;
}

}  // namespace metricsfm::test
