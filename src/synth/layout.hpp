// Internal to src/synth: the furniture layout and the camera paths.
#pragma once

#include "metricsfm/synth.hpp"
#include "random.hpp"

namespace metricsfm::synth {

// Room, materials and furniture (no cameras).
void GenerateLayout(const SynthConfig& config, Rng& rng, SynthScene& scene);
// Intrinsics and poses along the configured capture path.
void GenerateCameras(const SynthConfig& config, Rng& rng, SynthScene& scene);

double DrawHeight(const HeightPrior& prior, Rng& rng);

}  // namespace metricsfm::synth
