// Test helpers for the metric stage: a synthetic room's scan and truth cameras (heights from our
// priors), moved by a random similarity, then aligned and segmented by the production stages.
#pragma once

#include <cstdint>
#include <random>

#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/refine.hpp"
#include "metricsfm/synth.hpp"

namespace metricsfm::test {

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng);
// Scale log-uniform in [lo, hi], random rotation, translation of a few metres (input units).
Similarity RandomInputTransform(std::mt19937_64& rng, double lo, double hi);

// The truth cameras of a scene as a COLMAP model (metres, world frame; no 2D points).
Reconstruction TruthModel(const SynthScene& scene);

struct MetricCase {
  SynthScene scene;
  Similarity to_input;        // metres -> input units
  PointCloud cloud;           // input frame
  Reconstruction cameras;     // input frame
  AlignedScene aligned;       // AlignAndSegment of cloud + cameras
};
MetricCase MakeMetricCase(const SynthConfig& config, double spacing, const Similarity& to_input);

}  // namespace metricsfm::test
