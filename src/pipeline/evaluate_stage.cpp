#include "metricsfm/pipeline/evaluate_stage.hpp"

#include <cmath>

#include "metricsfm/pipeline/workspace.hpp"

namespace metricsfm {

EvalResult RunEvaluate(const EvalOptions& o) {
  const EvalResult res = Evaluate(o);
  if (o.workspace.empty() || !o.out.empty()) return res;
  Workspace ws(o.workspace);
  std::vector<std::pair<std::string, double>> figures{{"seconds", res.seconds}};
  if (std::isfinite(res.scale_error_pct)) figures.emplace_back("scale_error_pct", res.scale_error_pct);
  if (std::isfinite(res.gravity_error_deg)) figures.emplace_back("gravity_error_deg", res.gravity_error_deg);
  if (std::isfinite(res.gravity_error_orientations_deg))
    figures.emplace_back("gravity_error_orientations_deg", res.gravity_error_orientations_deg);
  if (res.has_cloud) figures.emplace_back("median_distance_m", res.dist_model_to_reference.median);
  ws.RecordStage("evaluate", figures);
  return res;
}

}  // namespace metricsfm
