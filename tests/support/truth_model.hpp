// A generated scene's truth cameras as a COLMAP model.
#pragma once

#include <string>

#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/synth.hpp"

namespace metricsfm::test {

// One camera (id 1) and an image per pose (ids from 1, in pose order) named pose name +
// `name_suffix` (".jpg" to match the files WriteSynthDataset writes); metres, world frame, no
// 2D or 3D points.
Reconstruction TruthModel(const SynthScene& scene, const std::string& name_suffix = "");

}  // namespace metricsfm::test
