// The registration functions of metricsfm/eval.hpp, on those of metricsfm_geometry; and the
// robust size of a cloud that picks their voxel and radii.
#include <algorithm>
#include <cmath>

#include "eval_internal.hpp"
#include "metricsfm/eval.hpp"
#include "metricsfm/geometry/registration.hpp"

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

PointCloud Downsample(const PointCloud& cloud, double voxel) { return geometry::Downsample(cloud, voxel); }

void EstimateNormals(PointCloud& cloud, double radius, int threads) { geometry::EstimateNormals(cloud, radius, threads); }

Eigen::Matrix4d AlignByFeatures(const PointCloud& model, const PointCloud& reference, double voxel, int threads) {
  return geometry::AlignByFeatures(model, reference, voxel, threads);
}

IcpResult RefineIcp(const std::vector<Eigen::Vector3f>& model, const PointCloud& reference, const Eigen::Matrix4d& initial,
                    const IcpOptions& options) {
  geometry::IcpOptions o;
  o.radii_m = options.radii_m;
  o.iterations_per_radius = options.iterations_per_radius;
  o.estimate_scale = options.estimate_scale;
  o.threads = options.threads;
  const geometry::IcpResult r = geometry::RefineIcp(model, reference, initial, o);
  IcpResult result;
  result.transform = r.transform;
  result.scale = r.scale;
  result.rms = r.rms;
  result.inlier_fraction = r.inlier_fraction;
  return result;
}

}  // namespace metricsfm
