// The scale stage's controller: WS/aligned (and the model and cloud it came from) to WS/metric/
// (docs/scale.md): the furniture scale, its Ceres refinement, the metric model and
// transform.json; when the scale is undetermined, the aligned unscaled model in
// WS/metric/unscaled/ and transform.json with the reason. Then WS/report.html.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "metricsfm/pipeline/align_stage.hpp"
#include "metricsfm/pipeline/artifacts.hpp"
#include "metricsfm/pipeline/workspace.hpp"
#include "metricsfm/refine.hpp"

namespace metricsfm {

struct ScaleStageOptions {
  SourceOptions source;           // what WS/aligned was made from (as for RunAlign)
  MetricOptions metric;
  bool force = false;             // recompute even when WS/metric is current

  void Check() const;
};

struct ScaleSummary {
  TransformRecord transform;      // status "ok": what transform.json holds
  std::vector<std::string> warnings;
  bool resumed = false;           // WS/metric was current for the same alignment and options
  double seconds = 0;
  std::filesystem::path metric_dir;
};

// Needs a current WS/aligned (RunAlign first). Throws kScaleUndetermined with the reason after
// writing the unscaled model (also when resumed), kBadInput when WS/aligned is missing or stale.
ScaleSummary RunScale(const ScaleStageOptions& options, Workspace& ws);

// The writers RunScale uses, for callers that computed the result themselves: the metric model
// and transform.json into WS/metric (removing WS/metric/unscaled), or the documented refusal
// (the aligned, unscaled model in WS/metric/unscaled, no stale metric files, the reason).
void WriteMetricModel(const ScaleInputs& inputs, const MetricResult& result, const MetricOptions& options,
                      const Workspace& ws);
void WriteScaleRefusal(const ScaleInputs& inputs, const MetricOptions& options, const std::string& reason,
                       const Workspace& ws);

// WS/report.html from the workspace's artifacts (JSON files, the floor plan, and the metric
// cloud for the 3D view, subsampled to max_view_points: 10 bytes a point in the page, so the
// default keeps a page under about 15 MB); returns its path.
struct ReportOptions {
  std::size_t max_view_points = 1000000;
  void Check() const;  // kUsage naming the option
};
std::filesystem::path RunReport(const Workspace& ws, const ReportOptions& options = {});

}  // namespace metricsfm
