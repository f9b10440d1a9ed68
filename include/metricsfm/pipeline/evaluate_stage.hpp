// The evaluate stage's controller: a workspace's metric model (or any model or cloud) against a
// laser scan and/or reference poses; WS/eval/ and report.json's "evaluate" entry.
#pragma once

#include "metricsfm/eval.hpp"

namespace metricsfm {

// Evaluate(options); when it scored a workspace into WS/eval, records the stage in report.json.
EvalResult RunEvaluate(const EvalOptions& options);

}  // namespace metricsfm
