// Subcommands of the metricsfm program. Each Add* registers its options on the app and the
// callback that wires the stages together; no algorithm lives in src/cli.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace metricsfm::cli {

struct GlobalOptions {
  std::string workspace;
  int threads = 0;  // 0: all cores
  bool verbose = false;
  bool quiet = false;
  std::string colmap;  // explicit path to the colmap binary
};

void AddRun(CLI::App& app, GlobalOptions& global);
void AddReconstruct(CLI::App& app, GlobalOptions& global);
void AddScale(CLI::App& app, GlobalOptions& global);
void AddEvaluate(CLI::App& app, GlobalOptions& global);
void AddSynth(CLI::App& app, GlobalOptions& global);
void AddConvert(CLI::App& app, GlobalOptions& global);
void AddInfo(CLI::App& app, GlobalOptions& global);

// Throws kNotBuilt: the stages that this build does not have yet, by name.
[[noreturn]] void StagesNotBuilt(const std::string& command, const std::string& stages);

}  // namespace metricsfm::cli
