// Internal to src/scale: the weak room cues (the ceiling's height, the cameras' median height
// above the floor) that rank the readings furniture leaves open, with priors from real spreads.
#pragma once

#include <vector>

#include "metricsfm/scale.hpp"

namespace metricsfm::scale_internal {

// A log-normal prior on a height above the floor, in metres.
struct RoomCuePrior {
  const char* name;
  double median_m, log_sd;
};
// Ceilings 2.2-3.3 m (95 %; homes 2.4-2.7 m, offices 2.6-3.0 m, older buildings higher); the
// median height of hand-held cameras 1.2-1.7 m (photos and video are taken between chest and eye level).
inline constexpr RoomCuePrior kCeilingCue{"ceiling_height", 2.7, 0.10};
inline constexpr RoomCuePrior kCameraCue{"camera_height", 1.43, 0.09};

// log prior (up to a constant) of a height of `value_model` model units at u = log s; 0 when unknown.
double CueLogPrior(const RoomCuePrior& cue, double u, double value_model);
// Both cues at u: the ceiling from the context, the cameras from their median (0 = unknown).
double RoomLogPrior(double u, const ScaleContext& ctx, double median_camera);
// The cues at the chosen scale (modes[0]), each with what it added to it over the runner-up.
std::vector<ScaleCue> RoomCues(const ScaleContext& ctx, double median_camera, const std::vector<ScaleMode>& modes);

struct ImplausibleCue {
  const RoomCuePrior* cue = nullptr;  // nullptr: every known cue within max_z
  double value_m = 0;
};
// The first known cue more than max_z sd from its median at u.
ImplausibleCue FindImplausibleCue(double u, const ScaleContext& ctx, double median_camera, double max_z);

}  // namespace metricsfm::scale_internal
