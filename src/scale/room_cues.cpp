// The room cues: log-normal priors on the ceiling's and the cameras' heights above the floor.
#include "room_cues.hpp"

#include <cmath>
#include <utility>

namespace metricsfm::scale_internal {
namespace {

// The known cues and their values in model units.
std::vector<std::pair<const RoomCuePrior*, double>> Known(const ScaleContext& ctx, double median_camera) {
  std::vector<std::pair<const RoomCuePrior*, double>> out;
  if (ctx.ceiling_height > 0) out.emplace_back(&kCeilingCue, ctx.ceiling_height);
  if (median_camera > 0) out.emplace_back(&kCameraCue, median_camera);
  return out;
}

}  // namespace

double CueLogPrior(const RoomCuePrior& cue, double u, double value_model) {
  if (!(value_model > 0)) return 0;
  const double z = (u + std::log(value_model / cue.median_m)) / cue.log_sd;
  return -0.5 * z * z;
}

double RoomLogPrior(double u, const ScaleContext& ctx, double median_camera) {
  return CueLogPrior(kCeilingCue, u, ctx.ceiling_height) + CueLogPrior(kCameraCue, u, median_camera);
}

std::vector<ScaleCue> RoomCues(const ScaleContext& ctx, double median_camera, const std::vector<ScaleMode>& modes) {
  std::vector<ScaleCue> cues;
  const double u = std::log(modes[0].scale);
  for (const auto& [prior, value] : Known(ctx, median_camera)) {
    ScaleCue c;
    c.name = prior->name;
    c.value_model = value;
    c.value_m = value * modes[0].scale;
    c.prior_median_m = prior->median_m;
    c.prior_log_sd = prior->log_sd;
    if (modes.size() > 1)
      c.contribution = CueLogPrior(*prior, u, value) - CueLogPrior(*prior, std::log(modes[1].scale), value);
    cues.push_back(c);
  }
  return cues;
}

ImplausibleCue FindImplausibleCue(double u, const ScaleContext& ctx, double median_camera, double max_z) {
  for (const auto& [prior, value] : Known(ctx, median_camera))
    if (CueLogPrior(*prior, u, value) < -0.5 * max_z * max_z) return {prior, value * std::exp(u)};
  return {};
}

}  // namespace metricsfm::scale_internal
