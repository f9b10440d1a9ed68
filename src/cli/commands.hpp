// Subcommands of the metricsfm program. Each Add* binds its flags to the library's option
// structs (their defaults are the library's, shown by --help) and calls the pipeline's stage
// controllers; no algorithm and no workspace path lives in src/cli.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "metricsfm/pipeline/measure_stage.hpp"
#include "metricsfm/pipeline/mesh_stage.hpp"
#include "metricsfm/pipeline/scale_stage.hpp"
#include "metricsfm/pipeline/workspace_lease.hpp"

namespace metricsfm::cli {

struct GlobalOptions {
  std::string workspace;
  int threads = 0;  // 0: all cores
  bool verbose = false;
  bool quiet = false;
  std::string colmap;  // explicit path to the colmap binary

  void Check() const { CheckThreads("--threads", threads); }
};

// The flags of the align and scale stages, shared by `align`, `scale` and `run`.
struct ScaleCommand {
  ScaleStageOptions scale;   // scale.source also feeds the align stage
  AlignStageOptions align;
  std::string region;        // "" = the priors table's default region
  std::string priors;        // a user's table instead of the bundled one
  bool force = false;

  // The options with the global ones and the priors table applied; checks them.
  void Resolve(const GlobalOptions& global);
  // --workspace, else the folder beside --model or --cloud (kUsage when none is given).
  std::filesystem::path WorkspaceRoot(const GlobalOptions& global) const;
};
void AddAlignFlags(CLI::App* cmd, ScaleCommand& command);   // --no-image-lines
void AddScaleFlags(CLI::App* cmd, ScaleCommand& command);   // --no-image-lines, --region, --priors
// align + segment -> WS/aligned, scale + refine -> WS/metric, WS/report.html; prints a summary.
// Resolve first; the caller holds the workspace's lease.
void RunAlignAndScale(ScaleCommand& command, const GlobalOptions& global, bool scale);

// WS/metric/room.json from the workspace's metric model; prints the figures.
void RunMeasureAndPrint(const MeasureStageOptions& options, Workspace& ws);

// WS/metric/mesh.ply from the metric cloud; prints its size and its distance to the cloud.
void AddMeshFlags(CLI::App* cmd, MeshOptions& options);  // --mesh-depth, --mesh-trim
void RunMeshAndPrint(MeshOptions options, const GlobalOptions& global, Workspace& ws);

void AddRun(CLI::App& app, GlobalOptions& global);
void AddMesh(CLI::App& app, GlobalOptions& global);
void AddMeasure(CLI::App& app, GlobalOptions& global);
void AddReconstruct(CLI::App& app, GlobalOptions& global);
void AddScale(CLI::App& app, GlobalOptions& global);
void AddAlign(CLI::App& app, GlobalOptions& global);
void AddEvaluate(CLI::App& app, GlobalOptions& global);
void AddSynth(CLI::App& app, GlobalOptions& global);
void AddConvert(CLI::App& app, GlobalOptions& global);
void AddInfo(CLI::App& app, GlobalOptions& global);
void AddBatch(CLI::App& app, GlobalOptions& global);

// "" when `options` are flags `metricsfm run` accepts (parsed by the real command line, values
// checked), else CLI11's complaint: the batch manifest's check of its options column.
std::string CheckRunFlags(const std::vector<std::string>& options);

}  // namespace metricsfm::cli
