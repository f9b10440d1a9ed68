// Internal to src/synth: the furniture layout and the camera paths.
#pragma once

#include "metricsfm/synth.hpp"
#include "random.hpp"

namespace metricsfm::synth {

// Room, materials and furniture (no cameras).
void GenerateLayout(const SynthConfig& config, Rng& rng, SynthScene& scene);
// Intrinsics and poses along the configured capture path.
void GenerateCameras(const SynthConfig& config, Rng& rng, SynthScene& scene);

// A flat of 2-4 rooms (flat.cpp), and the walk or collection through its rooms (flat_path.cpp).
void GenerateFlat(const SynthConfig& config, Rng& rng, SynthScene& scene);
void GenerateFlatCameras(const SynthConfig& config, Rng& rng, SynthScene& scene);

// Shared by the paths (camera_path.cpp): the camera from the config, the axes looking along yaw
// pitched down and rolled, smooth noise in [-1, 1] along a path parameter, frame names.
void SetCamera(const SynthConfig& config, SynthScene& scene);
Eigen::Matrix3d LookRotation(double yaw, double pitch, double roll);
double Wobble(double t, std::uint64_t seed);
std::string FrameName(int i, const char* prefix);

double DrawHeight(const HeightPrior& prior, Rng& rng);

}  // namespace metricsfm::synth
