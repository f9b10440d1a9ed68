// Evaluate(): loading, evaluating and writing, composed. What a workspace adds (its metric
// model, its record, WS/eval) is the pipeline's evaluate stage.
#include <filesystem>

#include "metricsfm/error.hpp"
#include "metricsfm/eval.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/stopwatch.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

void CheckEvalOptions(const EvalOptions& o) {
  o.Check();
  if (o.reference.empty() && o.reference_poses.empty())
    throw Error(ErrorKind::kUsage, "evaluate needs a reference: --reference SCAN and/or --reference-poses FILE");
  if (o.model_dir.empty() && o.cloud.empty())
    throw Error(ErrorKind::kUsage, "evaluate needs a model: --workspace DIR, --model DIR or --cloud FILE");
  if (o.initial == InitialAlignment::kTransform && !o.initial_transform)
    throw Error(ErrorKind::kUsage, "initial alignment 'transform' needs the transform");
}

}  // namespace

void EvalOptions::Check() const {
  if (reference_unit_scale != 0) CheckRange("--reference-unit", reference_unit_scale, 1e-6, 1e6);
  if (!reference_up.allFinite() || !(reference_up.norm() > 0))
    throw Error(ErrorKind::kUsage, "--reference-up must be a finite, non-zero direction");
  CheckPositive("EvalOptions.max_timestamp_gap_s", max_timestamp_gap_s);
  for (double t : thresholds_m) CheckPositive("EvalOptions.thresholds_m", t);
  CheckNonNegative("EvalOptions.icp_voxel_m", icp_voxel_m);
  CheckThreads("--threads", threads);
}

EvalResult Evaluate(const EvalOptions& o) { return Evaluate(o, EvalRecord{}); }

EvalResult Evaluate(const EvalOptions& o, const EvalRecord& record) {
  const Stopwatch watch;
  CheckEvalOptions(o);
  Progress progress("evaluate", 6);
  EvalInputs in = LoadEvalInputs(o, &progress);
  in.record = record;
  EvalResult res = EvaluateInputs(in, o, &progress);
  res.seconds = watch.Seconds();
  res.out_dir = !o.out.empty() ? o.out : DefaultEvalOutDir(in);
  WriteEvalOutputs(in, res, res.out_dir, o.write_report);
  progress.Advance();
  progress.Finish();
  return res;
}

}  // namespace metricsfm
