#include "metricsfm/segment.hpp"

namespace metricsfm {

void SegmentOptions::Check() const {
  CheckRange("SegmentOptions.k_neighbors", k_neighbors, 3, 1000);
  CheckRange("SegmentOptions.smoothness_deg", smoothness_deg, 0.0, 90.0);
  CheckNonNegative("SegmentOptions.curvature", curvature);
  CheckThreads("--threads", threads);
  CheckPositive("SegmentOptions.voxel_factor", voxel_factor);
  CheckRange("SegmentOptions.min_segment_voxels", min_segment_voxels, 1, 100000000);
  CheckRange("SegmentOptions.horizontal_deg", horizontal_deg, 0.0, 45.0);
  CheckNonNegative("SegmentOptions.min_ceiling_height", min_ceiling_height);
  CheckRange("SegmentOptions.ceiling_min_area_ratio", ceiling_min_area_ratio, 0.0, 1.0);
  CheckRange("SegmentOptions.ceiling_min_sparse_area_ratio", ceiling_min_sparse_area_ratio, 0.0, 1.0);
  CheckRange("SegmentOptions.ceiling_max_above_share", ceiling_max_above_share, 0.0, 1.0);
  CheckRange("SegmentOptions.ceiling_min_plan_span", ceiling_min_plan_span, 0.0, 1.0);
}

OptionList SegmentOptions::ToList() const {
  OptionList l;
  l.Add("k_neighbors", k_neighbors).Add("smoothness_deg", smoothness_deg).Add("curvature", curvature);
  l.Add("voxel_factor", voxel_factor).Add("min_segment_voxels", min_segment_voxels);
  l.Add("horizontal_deg", horizontal_deg).Add("min_ceiling_height", min_ceiling_height);
  l.Add("ceiling_min_area_ratio", ceiling_min_area_ratio);
  l.Add("ceiling_min_sparse_area_ratio", ceiling_min_sparse_area_ratio).Add("ceiling_max_above_share", ceiling_max_above_share);
  l.Add("ceiling_min_plan_span", ceiling_min_plan_span).Add("measure_side_cover", measure_side_cover);
  return l;
}

}  // namespace metricsfm
