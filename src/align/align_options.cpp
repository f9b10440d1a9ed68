#include "metricsfm/align.hpp"

namespace metricsfm {

void VerticalLinesOptions::Check() const {
  CheckPositive("VerticalLinesOptions.min_length_px", min_length_px);
  CheckRange("VerticalLinesOptions.max_image_size", max_image_size, 64, 100000);
  CheckRange("VerticalLinesOptions.start_window_deg", start_window_deg, 0.0, 90.0);
  CheckRange("VerticalLinesOptions.inlier_deg", inlier_deg, 0.0, 90.0);
  CheckRange("VerticalLinesOptions.min_lines", min_lines, 2, 10000000);
  CheckRange("VerticalLinesOptions.min_images", min_images, 1, 1000000);
  CheckRange("VerticalLinesOptions.min_conditioning", min_conditioning, 0.0, 1.0);
  CheckThreads("--threads", threads);
}

OptionList VerticalLinesOptions::ToList() const {
  OptionList l;
  l.Add("min_length_px", min_length_px).Add("max_image_size", max_image_size);
  l.Add("start_window_deg", start_window_deg).Add("inlier_deg", inlier_deg).Add("min_lines", min_lines);
  l.Add("min_images", min_images).Add("min_conditioning", min_conditioning);
  return l;
}

void AlignOptions::Check() const {
  CheckThreads("--threads", threads);
  CheckRange("AlignOptions.k_neighbors", k_neighbors, 3, 1000);
  CheckPositive("AlignOptions.voxel_factor", voxel_factor);
  CheckRange("AlignOptions.smoothness_deg", smoothness_deg, 0.0, 90.0);
  CheckNonNegative("AlignOptions.curvature", curvature);
  CheckRange("AlignOptions.min_region_voxels", min_region_voxels, 1, 100000000);
  CheckRange("AlignOptions.horizontal_deg", horizontal_deg, 0.0, 45.0);
  CheckNonNegative("AlignOptions.finer_floor_voxel_factor", finer_floor_voxel_factor);
  lines.Check();
}

OptionList AlignOptions::ToList() const {
  OptionList l;
  l.Add("k_neighbors", k_neighbors).Add("voxel_factor", voxel_factor).Add("smoothness_deg", smoothness_deg);
  l.Add("curvature", curvature).Add("min_region_voxels", min_region_voxels).Add("horizontal_deg", horizontal_deg);
  l.Add("finer_floor_voxel_factor", finer_floor_voxel_factor).Add("manhattan_yaw", manhattan_yaw);
  l.Add("images", images).Append("lines", lines.ToList());
  return l;
}

}  // namespace metricsfm
