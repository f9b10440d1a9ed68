// A closed box room as a point cloud: a scan with exact planes for the evaluation and report tests.
#pragma once

#include <Eigen/Core>

#include "metricsfm/io/point_cloud.hpp"

namespace metricsfm::test {

// The six faces of the box [0, size] sampled on a grid every `spacing` (floor at z = 0).
PointCloud BoxRoomScan(const Eigen::Vector3f& size, float spacing);

}  // namespace metricsfm::test
