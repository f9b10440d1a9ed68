#include "support/metric_case.hpp"

#include "metricsfm/geometry/transform.hpp"
#include "metricsfm/align.hpp"
#include "metricsfm/segment.hpp"

namespace metricsfm::test {

MetricCase MakeMetricCase(const SynthConfig& config, double spacing, const metricsfm::Similarity& to_input) {
  MetricCase c;
  c.scene = GenerateScene(config);
  c.to_input = to_input;
  c.cloud = TransformCloud(SampleScan(c.scene, spacing), to_input);
  c.cameras = TransformModel(TruthModel(c.scene), to_input);
  AlignOptions ao;
  ao.threads = 2;
  SegmentOptions so;
  so.threads = 2;
  c.aligned = AlignAndSegment(c.cloud, &c.cameras, ao, so, "synthetic room");
  return c;
}

}  // namespace metricsfm::test
