// Internal to src/eval: helpers shared by its files.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace metricsfm {

// Diagonal of the box between the 2nd and 98th percentiles of each coordinate (robust size).
double RobustDiagonal(const std::vector<Eigen::Vector3f>& points);

}  // namespace metricsfm
