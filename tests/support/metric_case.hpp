// Test helpers for the metric stage: a synthetic room's scan and truth cameras (heights from our
// priors), moved by a random similarity, then aligned and segmented by the production stages.
#pragma once

#include <cstdint>

#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/refine.hpp"
#include "metricsfm/synth.hpp"
#include "support/random_transforms.hpp"
#include "support/truth_model.hpp"

namespace metricsfm::test {

struct MetricCase {
  SynthScene scene;
  metricsfm::Similarity to_input;  // metres -> input units
  PointCloud cloud;                // input frame
  Reconstruction cameras;          // input frame
  AlignedScene aligned;            // AlignAndSegment of cloud + cameras
};
MetricCase MakeMetricCase(const SynthConfig& config, double spacing, const metricsfm::Similarity& to_input);

}  // namespace metricsfm::test
