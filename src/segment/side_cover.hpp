// Internal to src/segment: how much of a horizontal top's outline is closed by sides reaching
// toward the floor (a box) rather than open (a table on legs).
#pragma once

#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/segment.hpp"

namespace metricsfm::segment_internal {

// Sets PlaneSegment::side_cover of every horizontal segment above the floor (not the ceiling),
// from the aligned cloud (floor at z = 0) and its labels; `voxel` is the analysis's voxel edge.
void MeasureSideCover(const PointCloud& aligned, double voxel, Segmentation& seg);

}  // namespace metricsfm::segment_internal
