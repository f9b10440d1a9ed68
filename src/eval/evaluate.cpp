// Evaluate(): loading, evaluating and writing composed for `metricsfm evaluate`. All that
// evaluate knows of the workspace layout is in the small functions at the top of this file.
#include <cmath>
#include <filesystem>

#include "metricsfm/error.hpp"
#include "metricsfm/eval.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/io/workspace.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/stopwatch.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// The metric model of a workspace, WS/metric/ (its COLMAP model, fused.ply), where --model and
// --cloud name none. Refuses a workspace that has neither.
EvalOptions WithWorkspaceModel(const EvalOptions& o) {
  EvalOptions r = o;
  const fs::path metric_dir = o.workspace / "metric";
  if (o.model_dir.empty() && HasModel(metric_dir)) r.model_dir = metric_dir;
  if (o.cloud.empty() && o.model_dir.empty() && fs::exists(metric_dir / "fused.ply")) r.cloud = metric_dir / "fused.ply";
  if (r.cloud.empty() && r.model_dir.empty())
    ThrowBadInput(metric_dir.string(), "",
                  "no metric model to evaluate: neither fused.ply nor a COLMAP model (run 'metricsfm scale' first, or give --model/--cloud)");
  return r;
}

// The scale stage's record in a workspace: the estimate, the aligned segments, the run's stages.
EvalRecord ReadWorkspaceRecord(const fs::path& workspace) {
  return ReadEvalRecord(workspace / "metric" / "transform.json", workspace / "aligned" / "segments.json",
                        workspace / "report.json");
}

fs::path WorkspaceEvalDir(const fs::path& workspace) { return workspace / "eval"; }

// The evaluate stage's figures into WS/report.json.
void RecordEvaluateStage(const fs::path& workspace, const EvalResult& res) {
  Workspace ws(workspace);
  std::vector<std::pair<std::string, double>> figures{{"seconds", res.seconds}};
  if (std::isfinite(res.scale_error_pct)) figures.emplace_back("scale_error_pct", res.scale_error_pct);
  if (std::isfinite(res.gravity_error_deg)) figures.emplace_back("gravity_error_deg", res.gravity_error_deg);
  if (std::isfinite(res.gravity_error_orientations_deg))
    figures.emplace_back("gravity_error_orientations_deg", res.gravity_error_orientations_deg);
  if (res.has_cloud) figures.emplace_back("median_distance_m", res.dist_model_to_reference.median);
  ws.RecordStage("evaluate", figures);
}

void CheckEvalOptions(const EvalOptions& o) {
  if (o.reference.empty() && o.reference_poses.empty())
    throw Error(ErrorKind::kUsage, "evaluate needs a reference: --reference SCAN and/or --reference-poses FILE");
  if (o.workspace.empty() && o.model_dir.empty() && o.cloud.empty())
    throw Error(ErrorKind::kUsage, "evaluate needs a model: --workspace DIR, --model DIR or --cloud FILE");
  if (o.initial == InitialAlignment::kTransform && !o.initial_transform)
    throw Error(ErrorKind::kUsage, "initial alignment 'transform' needs the transform");
}

}  // namespace

EvalResult Evaluate(const EvalOptions& o) {
  const Stopwatch watch;
  CheckEvalOptions(o);
  Progress progress("evaluate", 6);
  const bool in_workspace = !o.workspace.empty();
  EvalInputs in = LoadEvalInputs(in_workspace ? WithWorkspaceModel(o) : o, &progress);
  if (in_workspace) in.record = ReadWorkspaceRecord(o.workspace);
  EvalResult res = EvaluateInputs(in, o, &progress);
  res.seconds = watch.Seconds();
  res.out_dir = !o.out.empty() ? o.out : in_workspace ? WorkspaceEvalDir(o.workspace) : DefaultEvalOutDir(in);
  WriteEvalOutputs(in, res, res.out_dir, o.write_report);
  if (in_workspace && o.out.empty()) RecordEvaluateStage(o.workspace, res);
  progress.Advance();
  progress.Finish();
  return res;
}

}  // namespace metricsfm
