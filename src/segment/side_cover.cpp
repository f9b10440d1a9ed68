// The sides under a horizontal top. A box (cabinet, counter run, sideboard, a sofa's front) has
// faces from its top's outline down toward the floor; a table or a chair stands on legs and is
// open below. The outline is cut into bins; a bin is closed when points lie in a band just inside
// and outside the outline at three of four heights between 15 % and 75 % of the top's height,
// and is left out when something rises above the outline there (a wall behind the top, a chair's
// backrest): what stands above says nothing about what is below.
#include "side_cover.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace metricsfm::segment_internal {
namespace {

constexpr double kInsetOfWidth = 0.15;   // the band reaches this share of the top's width inside
constexpr double kOutsetVoxels = 2.0;    // and this many voxels outside the outline
constexpr double kBelowLo = 0.15, kBelowHi = 0.75;  // heights of the sides, shares of the top's
constexpr double kAboveLo = 1.15, kAboveHi = 1.6;   // heights that mark something rising above
constexpr int kSlices = 4, kMinSlices = 3;
constexpr int kShortSideBins = 10;
constexpr std::size_t kMinOwnPoints = 10;

// The top's footprint: a rectangle in its own principal axes, from the 2nd to the 98th percentile
// of its points (a few stray points do not move the outline).
struct Footprint {
  Eigen::Vector2d centre, e1, e2;
  double a0 = 0, b0 = 0, length = 0, width = 0;
};

double Percentile(std::vector<double> v, double f) {
  const auto k = static_cast<std::ptrdiff_t>(f * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

bool FitFootprint(const std::vector<Eigen::Vector2d>& own, Footprint& fp) {
  if (own.size() < kMinOwnPoints) return false;
  fp.centre.setZero();
  for (const auto& p : own) fp.centre += p;
  fp.centre /= static_cast<double>(own.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : own) cov += (p - fp.centre) * (p - fp.centre).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  fp.e1 = es.eigenvectors().col(1);
  fp.e2 = es.eigenvectors().col(0);
  std::vector<double> a, b;
  a.reserve(own.size());
  b.reserve(own.size());
  for (const auto& p : own) {
    a.push_back((p - fp.centre).dot(fp.e1));
    b.push_back((p - fp.centre).dot(fp.e2));
  }
  fp.a0 = Percentile(a, 0.02);
  fp.b0 = Percentile(b, 0.02);
  fp.length = Percentile(a, 0.98) - fp.a0;
  fp.width = Percentile(b, 0.98) - fp.b0;
  return fp.length > 0 && fp.width > 0;
}

double SideCover(const PointCloud& aligned, const std::vector<int>& labels, int id, double h, double voxel,
                 const Footprint& fp) {
  const double L = fp.length, W = fp.width, inset = kInsetOfWidth * W, outset = kOutsetVoxels * voxel;
  const int n_long = std::clamp(static_cast<int>(std::lround(L / W * kShortSideBins)), 1, 20 * kShortSideBins);
  const int bins = 2 * n_long + 2 * kShortSideBins;
  std::vector<unsigned> slices(static_cast<std::size_t>(bins), 0u);
  std::vector<char> above(static_cast<std::size_t>(bins), 0);
  for (std::size_t i = 0; i < aligned.size(); ++i) {
    if (labels[i] == id) continue;
    const Eigen::Vector3f& q = aligned.positions[i];
    const double z = q.z();
    const bool below = z >= kBelowLo * h && z < kBelowHi * h, high = z >= kAboveLo * h && z < kAboveHi * h;
    if (!below && !high) continue;  // also drops NaN
    const Eigen::Vector2d d2 = Eigen::Vector2d(q.x(), q.y()) - fp.centre;
    const double u = d2.dot(fp.e1) - fp.a0, v = d2.dot(fp.e2) - fp.b0;
    if (u < -outset || u > L + outset || v < -outset || v > W + outset) continue;
    const double inside[4] = {v, W - v, u, L - u};  // distance inside each side
    const int side = static_cast<int>(std::min_element(inside, inside + 4) - inside);
    if (inside[side] > inset) continue;
    const int bin = side < 2 ? (side == 0 ? 0 : n_long) + std::clamp(static_cast<int>(u / L * n_long), 0, n_long - 1)
                             : 2 * n_long + (side == 2 ? 0 : kShortSideBins) +
                                   std::clamp(static_cast<int>(v / W * kShortSideBins), 0, kShortSideBins - 1);
    if (high) {
      if (inside[side] <= voxel) above[static_cast<std::size_t>(bin)] = 1;
      continue;
    }
    const int slice = std::clamp(static_cast<int>((z / h - kBelowLo) / (kBelowHi - kBelowLo) * kSlices), 0, kSlices - 1);
    slices[static_cast<std::size_t>(bin)] |= 1u << slice;
  }
  int known = 0, closed = 0;
  for (int k = 0; k < bins; ++k) {
    if (above[static_cast<std::size_t>(k)]) continue;
    ++known;
    if (std::popcount(slices[static_cast<std::size_t>(k)]) >= kMinSlices) ++closed;
  }
  // Too little of the outline free above it (a top in a corner, under a shelf): unknown.
  if (4 * known < bins) return -1.0;
  return static_cast<double>(closed) / known;
}

}  // namespace

void MeasureSideCover(const PointCloud& aligned, double voxel, Segmentation& seg) {
  std::vector<std::vector<Eigen::Vector2d>> own(seg.segments.size());
  std::vector<bool> wanted(seg.segments.size(), false);
  for (const auto& s : seg.segments)
    wanted[static_cast<std::size_t>(s.id)] = s.kind == SegmentClass::kHorizontal && !s.is_floor && !s.is_ceiling &&
                                             s.height > 0;
  for (std::size_t i = 0; i < aligned.size(); ++i) {
    const int l = seg.labels[i];
    if (l >= 0 && wanted[static_cast<std::size_t>(l)])
      own[static_cast<std::size_t>(l)].emplace_back(aligned.positions[i].x(), aligned.positions[i].y());
  }
  for (auto& s : seg.segments) {
    Footprint fp;
    const auto r = static_cast<std::size_t>(s.id);
    if (!wanted[r] || !FitFootprint(own[r], fp)) continue;
    s.side_cover = SideCover(aligned, seg.labels, s.id, s.height, voxel, fp);
  }
}

}  // namespace metricsfm::segment_internal
