#include "metricsfm/dense.hpp"

namespace metricsfm {

void MvsOptions::Check() const {
  CheckRange("MvsOptions.max_image_size", max_image_size, 0, 100000);
  CheckRange("MvsOptions.max_image_scale", max_image_scale, 0.0, 1.0);
  CheckRange("MvsOptions.num_sources", num_sources, 1, 64);
  CheckRange("MvsOptions.best_sources", best_sources, 1, num_sources);
  CheckRange("MvsOptions.window_radius", window_radius, 1, 64);
  CheckRange("MvsOptions.window_step", window_step, 1, window_radius);
  CheckRange("MvsOptions.iterations", iterations, 0, 100);
  CheckRange("MvsOptions.min_triangulation_angle_deg", min_triangulation_angle_deg, 0.0, 90.0);
  CheckRange("MvsOptions.max_cost", max_cost, 0.0, 2.0);
  CheckNonNegative("MvsOptions.min_texture", min_texture);
  CheckRange("MvsOptions.min_consistent", min_consistent, 0, 64);
  CheckPositive("MvsOptions.max_reprojection_px", max_reprojection_px);
  CheckPositive("MvsOptions.max_relative_depth", max_relative_depth);
  CheckRange("MvsOptions.max_planes", max_planes, 0, 1000);
  CheckRange("MvsOptions.plane_min_share", plane_min_share, 0.0, 1.0);
  CheckPositive("MvsOptions.plane_inlier_distance", plane_inlier_distance);
  CheckRange("MvsOptions.plane_max_normal_deg", plane_max_normal_deg, 0.0, 90.0);
  CheckPositive("MvsOptions.plane_cell", plane_cell);
  CheckNonNegative("MvsOptions.plane_close", plane_close);
  CheckRange("MvsOptions.plane_ransac_iterations", plane_ransac_iterations, 1, 1000000);
  CheckRange("MvsOptions.plane_max_incidence_deg", plane_max_incidence_deg, 0.0, 90.0);
  CheckNonNegative("MvsOptions.plane_free_space", plane_free_space);
  CheckNonNegative("MvsOptions.plane_uniform_std", plane_uniform_std);
  CheckNonNegative("MvsOptions.plane_max_brightness_difference", plane_max_brightness_difference);
  CheckNonNegative("MvsOptions.plane_min_ncc", plane_min_ncc);
  CheckRange("MvsOptions.plane_min_views", plane_min_views, 1, 64);
  CheckThreads("--threads", threads);
}

OptionList MvsOptions::ToList() const {
  OptionList l;
  l.Add("max_image_size", max_image_size).Add("max_image_scale", max_image_scale).Add("num_sources", num_sources);
  l.Add("best_sources", best_sources).Add("window_radius", window_radius).Add("window_step", window_step);
  l.Add("iterations", iterations).Add("min_triangulation_angle_deg", min_triangulation_angle_deg);
  l.Add("max_cost", max_cost).Add("min_texture", min_texture).Add("min_consistent", min_consistent);
  l.Add("max_reprojection_px", max_reprojection_px).Add("max_relative_depth", max_relative_depth).Add("seed", seed);
  l.Add("plane_fill", plane_fill).Add("max_planes", max_planes).Add("plane_min_share", plane_min_share);
  l.Add("plane_fit_max_cost", plane_fit_max_cost).Add("plane_inlier_distance", plane_inlier_distance);
  l.Add("plane_max_normal_deg", plane_max_normal_deg).Add("plane_cell", plane_cell).Add("plane_close", plane_close);
  l.Add("plane_ransac_iterations", plane_ransac_iterations).Add("plane_manhattan_walls", plane_manhattan_walls);
  l.Add("plane_inner_walls", plane_inner_walls);
  l.Add("plane_max_incidence_deg", plane_max_incidence_deg).Add("plane_free_space", plane_free_space);
  l.Add("plane_uniform_std", plane_uniform_std).Add("plane_max_brightness_difference", plane_max_brightness_difference);
  l.Add("plane_min_ncc", plane_min_ncc).Add("plane_min_views", plane_min_views);
  return l;
}

void FusionOptions::Check() const {
  CheckRange("FusionOptions.min_num_pixels", min_num_pixels, 1, 1000);
  CheckPositive("FusionOptions.max_reproj_error", max_reproj_error);
  CheckPositive("FusionOptions.max_depth_error", max_depth_error);
  CheckRange("FusionOptions.max_normal_error", max_normal_error, 0.0, 180.0);
}

OptionList FusionOptions::ToList() const {
  OptionList l;
  l.Add("min_num_pixels", min_num_pixels).Add("max_reproj_error", max_reproj_error);
  l.Add("max_depth_error", max_depth_error).Add("max_normal_error", max_normal_error);
  return l;
}

}  // namespace metricsfm
