// The evaluate stage's controller: a workspace's metric model (or any model or cloud) against a
// laser scan and/or reference poses, into WS/eval/ and report.json's "evaluate" entry.
#pragma once

#include "metricsfm/eval.hpp"
#include "metricsfm/pipeline/workspace.hpp"

namespace metricsfm {

// Without a workspace: Evaluate(options). With one: scores WS/metric/ (its COLMAP model and
// fused.ply) unless options name a model or cloud, reports the scale stage's record
// (transform.json, segments.json, report.json), writes to WS/eval/ unless options.out is set, and
// then records the stage in WS/report.json. Throws kBadInput when the workspace has no metric model.
EvalResult RunEvaluate(const EvalOptions& options, Workspace* ws);

}  // namespace metricsfm
