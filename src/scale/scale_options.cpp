#include "metricsfm/scale.hpp"

namespace metricsfm {

void ScaleOptions::Check() const {
  CheckRange("ScaleOptions.class_correlation", class_correlation, 0.0, 1.0);
  CheckRange("ScaleOptions.min_mode_posterior", min_mode_posterior, 0.0, 1.0);
  CheckRange("ScaleOptions.min_assigned", min_assigned, 1, 1000000);
  CheckRange("ScaleOptions.min_height_ratio", min_height_ratio, 1.0, 10.0);
  CheckRange("ScaleOptions.max_rel_sigma", max_rel_sigma, 1e-4, 10.0);
  CheckNonNegative("ScaleOptions.min_weight_points", min_weight_points);
  CheckRange("ScaleOptions.min_partial_floor_share", min_partial_floor_share, 0.0, 1.0);
  CheckPositive("ScaleOptions.min_camera_height_m", min_camera_height_m);
  CheckLess("ScaleOptions.min_camera_height_m", min_camera_height_m, "ScaleOptions.max_camera_height_m",
            max_camera_height_m);
  CheckRange("ScaleOptions.grid_step", grid_step, 1e-6, 0.1);
  CheckRange("--max-surface-tilt", max_surface_tilt_deg, 0.0, 90.0);
}

OptionList ScaleOptions::ToList() const {
  OptionList l;
  l.Add("class_correlation", class_correlation).Add("min_mode_posterior", min_mode_posterior);
  l.Add("min_assigned", min_assigned).Add("min_weight_points", min_weight_points).Add("min_points", min_points);
  l.Add("require_floor", require_floor).Add("min_partial_floor_share", min_partial_floor_share);
  l.Add("min_camera_height_m", min_camera_height_m).Add("max_camera_height_m", max_camera_height_m);
  l.Add("use_room_priors", use_room_priors).Add("grid_step", grid_step).Add("accept_best", accept_best);
  l.Add("min_height_ratio", min_height_ratio).Add("max_rel_sigma", max_rel_sigma);
  l.Add("max_surface_tilt_deg", max_surface_tilt_deg).Add("use_side_cover", use_side_cover);
  return l;
}

}  // namespace metricsfm
