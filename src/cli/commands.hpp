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

// Options of the scale stage, shared by `scale` and `run`.
struct ScaleCommandOptions {
  std::string model, cloud;  // instead of the workspace's own model and cloud
  std::string images;        // the model's images (up from their vertical edges); "" = the workspace's
  bool image_lines = true;   // --no-image-lines: up from the cameras and planes only
  std::string region;        // "" = the priors table's default region
  std::string priors;        // a user's table instead of the bundled one
};
void AddScaleOptions(CLI::App* cmd, ScaleCommandOptions& options);  // also --no-image-lines
// align + segment -> WS/aligned, scale + refine -> WS/metric, WS/report.html; prints a summary.
void RunScaleStages(const ScaleCommandOptions& options, const GlobalOptions& global);

void AddRun(CLI::App& app, GlobalOptions& global);
void AddReconstruct(CLI::App& app, GlobalOptions& global);
void AddScale(CLI::App& app, GlobalOptions& global);
void AddAlign(CLI::App& app, GlobalOptions& global);
void AddEvaluate(CLI::App& app, GlobalOptions& global);
void AddSynth(CLI::App& app, GlobalOptions& global);
void AddConvert(CLI::App& app, GlobalOptions& global);
void AddInfo(CLI::App& app, GlobalOptions& global);


}  // namespace metricsfm::cli
