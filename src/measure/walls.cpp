// Walls in plan: each vertical segment's points as a line (PCA), the room's axes from their
// normals, and the split of a segment that runs on round a shallow corner.
#include "walls.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "measure_internal.hpp"

namespace metricsfm::measure_internal {

std::optional<WallFit> FitWall(const std::vector<Eigen::Vector3d>& pts, int id, const MeasureOptions& o, double min_length) {
  if (pts.size() < 20) return std::nullopt;
  std::vector<double> z;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) {
    z.push_back(p.z());
    mean += p.head<2>();
  }
  const double top = Quantile(z, 0.95);
  if (top < o.min_wall_top_m || top - Quantile(z, 0.05) < o.min_wall_height_m) return std::nullopt;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) cov += (p.head<2>() - mean) * (p.head<2>() - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  WallFit w;
  w.segment = id;
  w.normal = eig.eigenvectors().col(0);
  w.tangent = eig.eigenvectors().col(1);
  w.centre = mean;
  std::vector<double> along;
  double ss = 0;
  for (const auto& p : pts) {
    const Eigen::Vector2d d = p.head<2>() - mean;
    ss += std::pow(w.normal.dot(d), 2);
    along.push_back(w.tangent.dot(d));
  }
  w.rms = std::sqrt(ss / static_cast<double>(pts.size()));
  w.t_lo = Quantile(along, 0.02);
  w.t_hi = Quantile(along, 0.98);
  if (w.t_hi - w.t_lo < min_length) return std::nullopt;
  w.weight = (w.t_hi - w.t_lo) * static_cast<double>(pts.size());
  return w;
}

// Walls' normals folded onto one quarter turn, then again over the walls
// within tolerance_deg of the first estimate's axes (a wall across a corner would pull it round).
double AxisAngle(const std::vector<WallFit>& walls, double tolerance_deg) {
  double theta = 0;
  for (int pass = 0; pass < 3; ++pass) {
    double s = 0, c = 0;
    for (const auto& w : walls) {
      const double phi = std::atan2(w.normal.y(), w.normal.x());
      const double off = std::remainder(phi - theta, kPi / 2);
      if (pass > 0 && std::abs(off) > tolerance_deg * kPi / 180) continue;
      s += w.weight * std::sin(4 * phi);
      c += w.weight * std::cos(4 * phi);
    }
    if (s == 0 && c == 0) break;
    theta = std::atan2(s, c) / 4;
  }
  if (theta < 0) theta += kPi / 2;
  return theta;
}

bool FacesAlong(const WallFit& w, const Eigen::Vector2d& axis, const MeasureOptions& o) {
  return std::abs(w.normal.dot(axis)) >= std::cos(o.manhattan_tolerance_deg * kPi / 180);
}


namespace {

constexpr double kBand = 0.05;       // m: a face's points lie this close to its line in plan
constexpr double kBin = 0.02;        // m: the line search's offset bins
constexpr double kAngleStep = 0.5;   // degrees between the directions searched
constexpr double kMinShare = 0.1;    // a further face holds at least this share of the segment's points ...
constexpr std::size_t kMinFace = 100;  // ... and this many
constexpr std::size_t kSample = 3000;  // points the search reads at most

struct PlanLine {
  double angle = 0;  // of its normal, radians in [0, pi)
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
  double offset = 0;
  double Distance(const Eigen::Vector2d& p) const { return std::abs(normal.dot(p) - offset); }
};

// The line holding most of the points within kBand, its normal at more than `tolerance` (radians)
// from every angle in `taken`; its inliers' PCA line.
std::optional<PlanLine> StrongestLine(const std::vector<Eigen::Vector2d>& xy, const std::vector<double>& taken, double tolerance) {
  const std::size_t stride = std::max<std::size_t>(1, xy.size() / kSample);
  const int radius = static_cast<int>(std::ceil(kBand / kBin));
  std::vector<int> hist;
  PlanLine best;
  int best_count = 0;
  for (double deg = 0; deg < 180; deg += kAngleStep) {
    const double a = deg * kPi / 180;
    if (std::any_of(taken.begin(), taken.end(), [&](double t) { return std::abs(std::remainder(a - t, kPi)) <= tolerance; })) continue;
    const Eigen::Vector2d n(std::cos(a), std::sin(a));
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < xy.size(); i += stride) {
      lo = std::min(lo, n.dot(xy[i]));
      hi = std::max(hi, n.dot(xy[i]));
    }
    hist.assign(static_cast<std::size_t>((hi - lo) / kBin) + 1, 0);
    for (std::size_t i = 0; i < xy.size(); i += stride) ++hist[static_cast<std::size_t>((n.dot(xy[i]) - lo) / kBin)];
    for (std::size_t b = 0; b < hist.size(); ++b) {
      int count = 0;
      for (int d = -radius; d <= radius; ++d) {
        const long k = static_cast<long>(b) + d;
        if (k >= 0 && k < static_cast<long>(hist.size())) count += hist[static_cast<std::size_t>(k)];
      }
      if (count > best_count) {
        best_count = count;
        best.angle = a;
        best.normal = n;
        best.offset = lo + (static_cast<double>(b) + 0.5) * kBin;
      }
    }
  }
  if (best_count == 0) return std::nullopt;
  for (int pass = 0; pass < 2; ++pass) {  // the inliers' own line
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    std::vector<const Eigen::Vector2d*> in;
    for (const auto& p : xy)
      if (best.Distance(p) <= kBand) in.push_back(&p);
    if (in.size() < 2) break;
    for (const auto* p : in) mean += *p / static_cast<double>(in.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto* p : in) cov += (*p - mean) * (*p - mean).transpose();
    Eigen::Vector2d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors().col(0);
    if (n.dot(best.normal) < 0) n = -n;
    best.normal = n;
    best.offset = n.dot(mean);
    best.angle = std::atan2(n.y(), n.x());
  }
  return best;
}

}  // namespace

std::vector<std::vector<Eigen::Vector3d>> SplitAtCreases(const std::vector<Eigen::Vector3d>& pts, double tolerance_deg) {
  const std::size_t min_face = std::max(kMinFace, static_cast<std::size_t>(kMinShare * static_cast<double>(pts.size())));
  if (pts.size() < 2 * min_face) return {pts};
  std::vector<Eigen::Vector2d> rest;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) {
    rest.push_back(p.head<2>());
    mean += p.head<2>() / static_cast<double>(pts.size());
  }
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : rest) cov += (p - mean) * (p - mean).transpose();
  const double spread = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()(0) / static_cast<double>(pts.size()));
  if (spread <= kBand) return {pts};  // one plane: its points lie about its line
  std::vector<PlanLine> lines;
  std::vector<double> taken;
  while (lines.size() < 3 && rest.size() >= min_face) {
    const auto line = StrongestLine(rest, taken, tolerance_deg * kPi / 180);
    if (!line) break;
    std::vector<Eigen::Vector2d> off;
    for (const auto& p : rest)
      if (line->Distance(p) > kBand) off.push_back(p);
    if (rest.size() - off.size() < min_face) break;
    lines.push_back(*line);
    taken.push_back(line->angle);
    rest.swap(off);
  }
  if (lines.size() < 2) return {pts};
  // Each point to the nearest face within kBand; the rest (strays, what stands against it) to the strongest.
  std::vector<std::vector<Eigen::Vector3d>> faces(lines.size());
  for (const auto& p : pts) {
    std::size_t face = 0;
    double nearest = kBand;
    for (std::size_t k = 0; k < lines.size(); ++k)
      if (lines[k].Distance(p.head<2>()) < nearest) {
        nearest = lines[k].Distance(p.head<2>());
        face = k;
      }
    faces[face].push_back(p);
  }
  return faces;
}

}  // namespace metricsfm::measure_internal
