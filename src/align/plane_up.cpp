// Up from the planes: a least-squares refinement around a first guess, the sign from where the
// horizontal surfaces and the bulk of the cloud lie, and, without cameras, the first guess from
// the dominant Manhattan frame.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>

#include "align_steps.hpp"

namespace metricsfm::align {

// Regions that are planes: rms thickness below a fifth of their smaller in-plane spread.
std::vector<PlaneInfo> PlanarRegions(const geometry::PlaneAnalysis& a) {
  std::vector<PlaneInfo> out;
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    const auto& reg = a.regions[r];
    if (reg.eigenvalues(0) > 0.04 * reg.eigenvalues(1)) continue;
    out.push_back({reg.normal, reg.centroid, static_cast<double>(reg.voxels.size()), static_cast<int>(r)});
  }
  return out;
}

// Least squares up for planes classified around `u`: horizontal normals parallel to it,
// vertical ones perpendicular: the top eigenvector of sum_h w n n^T - sum_v w n n^T.
Eigen::Vector3d RefineUp(const std::vector<PlaneInfo>& planes, Eigen::Vector3d u, double window_deg,
                         double* horizontal_weight) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  double wh = 0;
  const double c = std::cos(window_deg * kDeg), s = std::sin(window_deg * kDeg);
  for (const auto& p : planes) {
    const double d = std::abs(p.normal.dot(u));
    if (d >= c) {
      A += p.weight * p.normal * p.normal.transpose();
      wh += p.weight;
    } else if (d <= s) {
      A -= p.weight * p.normal * p.normal.transpose();
    }
  }
  *horizontal_weight = wh;
  if (wh <= 0) return u;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
  Eigen::Vector3d v = es.eigenvectors().col(2).normalized();
  return v.dot(u) < 0 ? -v : v;
}

AxisSpan VoxelSpan(std::vector<double> heights) {
  if (heights.empty()) return {};
  std::sort(heights.begin(), heights.end());
  const std::size_t n = heights.size();
  return {heights[n / 100], heights[n - 1 - n / 100]};
}

// Sign of up without cameras: furniture stands on the floor, so the horizontal surfaces and the
// bulk of the points between floor and ceiling sit in the lower part of the room. Returns a
// margin in [-1, 1]; positive means `u` points up.
double UpSignEvidence(const geometry::PlaneAnalysis& a, const std::vector<PlaneInfo>& planes, const Eigen::Vector3d& u) {
  std::vector<double> h(a.voxels.size());
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = u.dot(a.voxels[i].cast<double>());
  const auto [lo, hi] = VoxelSpan(h);
  const double mid = 0.5 * (lo + hi), band = 0.1 * (hi - lo);
  const double c = std::cos(10 * kDeg);
  double h_low = 0, h_high = 0;  // horizontal surfaces strictly between the extremes
  for (const auto& p : planes) {
    if (std::abs(p.normal.dot(u)) < c) continue;
    const double z = u.dot(p.centroid);
    if (z < lo + band || z > hi - band) continue;
    (z < mid ? h_low : h_high) += p.weight;
  }
  double m_low = 0, m_high = 0;  // all voxels strictly between the extremes
  for (double z : h) {
    if (z < lo + band || z > hi - band) continue;
    (z < mid ? m_low : m_high) += 1;
  }
  const double hs = h_low + h_high > 0 ? (h_low - h_high) / (h_low + h_high) : 0;
  const double ms = m_low + m_high > 0 ? (m_low - m_high) / (m_low + m_high) : 0;
  return std::abs(hs) > 0.2 ? hs : 0.5 * hs + 0.5 * ms;
}

// Without cameras: the axis of the dominant Manhattan frame that is most likely up. Each large
// plane's normal is a candidate, scored by the area parallel or perpendicular to it; of the
// best frame's (up to) three axes, up is the one with the most (completed) parallel area per
// squared extent of the cloud along it (rooms are lower than they are wide, and floor, ceiling
// and furniture tops add up to more area than a pair of walls), weighted by how lopsided the
// furniture is along it (furniture stands on the floor; it lines both walls of a pair) and by how
// many of the objects off the box's faces stand on one of its ends (OneEndContact: every piece of
// furniture reaches the floor, only those against a wall reach that wall). `ambiguity` gets the
// second-best score over the best.
Eigen::Vector3d ManhattanUp(const std::vector<PlaneInfo>& planes, const geometry::PlaneAnalysis& a, double* ambiguity) {
  const double c = std::cos(10 * kDeg), s = std::sin(10 * kDeg);
  auto support = [&](const Eigen::Vector3d& u) {
    double area = 0;
    for (const auto& p : planes) {
      const double d = std::abs(p.normal.dot(u));
      if (d >= c || d <= s) area += p.weight;
    }
    return area;
  };
  const std::size_t cands = std::min<std::size_t>(planes.size(), 12);
  std::vector<std::size_t> order(planes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t l, std::size_t r) { return planes[l].weight > planes[r].weight; });
  double best = -1;
  Eigen::Vector3d axis0 = planes[order[0]].normal;
  for (std::size_t k = 0; k < cands; ++k) {
    const double sc = support(planes[order[k]].normal);
    if (sc > best) best = sc, axis0 = planes[order[k]].normal;
  }
  // The other axes: the largest plane perpendicular to axis0, then the cross product.
  std::vector<Eigen::Vector3d> axes{axis0};
  for (std::size_t k : order)
    if (std::abs(planes[k].normal.dot(axis0)) <= s) {
      Eigen::Vector3d b = planes[k].normal - planes[k].normal.dot(axis0) * axis0;
      b.normalize();
      axes.push_back(b);
      axes.push_back(axis0.cross(b).normalized());
      break;
    }
  // The cloud's extent along u (1 % to 99 % of the voxels), and its parallel area as if the box
  // were whole: of its two end faces (floor and ceiling, or a pair of walls) the larger counts
  // twice, since captures miss one end far more often than both (a scan sees a fifth of the
  // ceiling, never less than most of the floor); the rest as it is.
  auto extent_and_area = [&](const Eigen::Vector3d& u, double& area) {
    std::vector<double> h(a.voxels.size());
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = u.dot(a.voxels[i].cast<double>());
    const auto [lo, hi] = VoxelSpan(std::move(h));
    const double band = 0.1 * (hi - lo);
    double low = 0, high = 0, middle = 0;
    for (const auto& p : planes) {
      if (std::abs(p.normal.dot(u)) < c) continue;
      const double z = u.dot(p.centroid);
      (z < lo + band ? low : z > hi - band ? high : middle) += p.weight;
    }
    area = 2 * std::max(low, high) + middle;
    return std::max(1e-30, hi - lo);
  };
  double best_score = -1, second = 0;
  Eigen::Vector3d up = axis0;
  const std::vector<double> standing = OneEndContact(a, axes);
  for (std::size_t j = 0; j < axes.size(); ++j) {
    const Eigen::Vector3d& ax = axes[j];
    double par = 0;
    const double e = extent_and_area(ax, par);
    const double score = par / (e * e) * (0.25 + std::abs(UpSignEvidence(a, planes, ax))) * (0.25 + standing[j]);
    if (score > best_score) {
      second = std::max(second, best_score);
      best_score = score, up = ax;
    } else {
      second = std::max(second, score);
    }
  }
  *ambiguity = best_score > 0 ? std::max(0.0, second) / best_score : 1;
  return up;
}

}  // namespace metricsfm::align
