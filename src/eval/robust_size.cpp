// The robust size of a cloud, which picks the registration's voxel and radii.
#include <algorithm>
#include <cmath>

#include "eval_internal.hpp"
#include "metricsfm/eval.hpp"

namespace metricsfm {

double RobustDiagonal(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() < 2) return 0;
  const std::size_t step = std::max<std::size_t>(1, points.size() / 200000);
  double sq = 0;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<float> v;
    for (std::size_t i = 0; i < points.size(); i += step) v.push_back(points[i][axis]);
    const auto lo = static_cast<std::ptrdiff_t>(0.02 * static_cast<double>(v.size() - 1));
    const auto hi = static_cast<std::ptrdiff_t>(0.98 * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + lo, v.end());
    const float a = v[static_cast<std::size_t>(lo)];
    std::nth_element(v.begin(), v.begin() + hi, v.end());
    const float b = v[static_cast<std::size_t>(hi)];
    sq += static_cast<double>(b - a) * (b - a);
  }
  return std::sqrt(sq);
}

}  // namespace metricsfm
