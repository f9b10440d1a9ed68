#include "metricsfm/pipeline/evaluate_stage.hpp"

#include <cmath>

#include "metricsfm/error.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/pipeline/artifacts.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// The metric model of a workspace, where the options name none.
EvalOptions WithWorkspaceModel(const EvalOptions& o, const Workspace& ws) {
  EvalOptions r = o;
  const fs::path metric_dir = ws.metric();
  if (o.model_dir.empty() && HasModel(metric_dir)) r.model_dir = metric_dir;
  if (o.cloud.empty() && o.model_dir.empty() && fs::exists(metric_dir / "fused.ply")) r.cloud = metric_dir / "fused.ply";
  if (r.cloud.empty() && r.model_dir.empty())
    ThrowBadInput(metric_dir.string(), "",
                  "no metric model to evaluate: neither fused.ply nor a COLMAP model (run 'metricsfm scale' first, or give --model/--cloud)");
  if (r.out.empty()) r.out = ws.eval();
  if (r.model_dir == metric_dir && fs::exists(ws.ingest_list())) {
    const IngestList list = ReadIngestList(ws.ingest_list());
    for (std::size_t i = 0; i < list.image_files.size(); ++i)
      if (list.image_files[i] != list.image_names[i]) r.image_names[list.image_files[i]] = list.image_names[i];
  }
  return r;
}

void RecordEvaluateStage(Workspace& ws, const EvalResult& res) {
  std::vector<std::pair<std::string, double>> figures{{"seconds", res.seconds}};
  if (std::isfinite(res.scale_error_pct)) figures.emplace_back("scale_error_pct", res.scale_error_pct);
  if (std::isfinite(res.gravity_error_deg)) figures.emplace_back("gravity_error_deg", res.gravity_error_deg);
  if (std::isfinite(res.gravity_error_orientations_deg))
    figures.emplace_back("gravity_error_orientations_deg", res.gravity_error_orientations_deg);
  if (res.has_cloud) figures.emplace_back("median_distance_m", res.dist_model_to_reference.median);
  ws.RecordStage("evaluate", figures);
}

}  // namespace

EvalResult RunEvaluate(const EvalOptions& o, Workspace* ws) {
  if (!ws) return Evaluate(o);
  if (o.reference.empty() && o.reference_poses.empty()) return Evaluate(o);  // Evaluate's usage error
  const EvalRecord record = ReadEvalRecord(ws->transform(), ws->segments_json(), ws->report());
  const EvalResult res = Evaluate(WithWorkspaceModel(o, *ws), record);
  if (o.out.empty()) RecordEvaluateStage(*ws, res);
  return res;
}

}  // namespace metricsfm
