// Scene planes for weak texture, found. Painted walls give NCC windows nothing but sensor noise,
// so PatchMatch's depths there scatter by a percent of the depth and the geometric filter rightly
// drops most of them: at the working size the walls, a third of a room's visible surface, come
// out 15-17 % covered. What is precise on and around them (edges, sockets, posters, corners, the
// floor) is enough to place the walls themselves; planar_fill.cpp then gives their depths to the
// empty pixels on them that the other views confirm.
//
// DetectScenePlanes: points from every view's filtered map; "precise" ones matched at a low
// PatchMatch cost. Sequential RANSAC over the precise points (normals agreeing, a Tukey refit)
// finds the large planes, each bounded by the cells its points occupy, gaps closed. With
// plane_manhattan_walls (default) only the horizontal ones are kept (floor, table tops: their
// texture makes them exact) and the walls come from a Manhattan layout instead (ManhattanWalls
// in manhattan_walls.cpp): vertical, at the yaw where the precise vertical points pile up
// sharpest (unless furniture set at an angle owns those: then the smallest rectangle's), each
// at the outermost level beyond the cameras whose precise inward-facing points
// cover at least half as much of the wall as the best level does; the faces standing inside
// them (an L-shaped room's inner corner, a tall cupboard) where the floor ends along a level
// that facing points pile up at (InnerWalls in inner_walls.cpp). RANSAC's own walls were a
// degree off, pulled by the furniture that stands against them and by the walls' noisy depths.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>

#include <Eigen/Eigenvalues>

#include "scene_planes_internal.hpp"

namespace metricsfm::dense {
namespace {

// Weighted least-squares plane (unit normal kept on n's side, offset) through the points.
void FitPlane(const std::vector<ScenePoint>& pts, const std::vector<std::size_t>& idx, const std::vector<double>& w,
              Eigen::Vector3f& n, float& d) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double wsum = 0;
  for (std::size_t j = 0; j < idx.size(); ++j) mean += w[j] * pts[idx[j]].X.cast<double>(), wsum += w[j];
  if (wsum <= 0) return;
  mean /= wsum;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t j = 0; j < idx.size(); ++j) {
    const Eigen::Vector3d e = pts[idx[j]].X.cast<double>() - mean;
    cov += w[j] * e * e.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d nn = es.eigenvectors().col(0);
  n = (nn.dot(n.cast<double>()) < 0 ? -nn : nn).cast<float>();
  d = -n.dot(mean.cast<float>());
}

// The plane refined over the points near it with Tukey's biweight at a scale taken from the
// residuals (MAD). A plain refit over a band narrower than the depth noise (walls) would keep
// whatever tilt RANSAC's three points had: every tilted band holds about as many points.
void RobustRefit(const std::vector<ScenePoint>& pts, const std::vector<std::size_t>& remaining, float thr,
                 float cos_normal, Eigen::Vector3f& n, float& d) {
  std::vector<std::size_t> near;
  std::vector<double> r, w;
  for (int it = 0; it < 8; ++it) {
    near.clear();
    r.clear();
    for (std::size_t k : remaining) {
      const float e = n.dot(pts[k].X) + d;
      if (std::abs(e) < 5 * thr && std::abs(n.dot(pts[k].n)) > cos_normal) near.push_back(k), r.push_back(e);
    }
    if (near.size() < 3) return;
    std::vector<double> a(r.size());
    for (std::size_t j = 0; j < r.size(); ++j) a[j] = std::abs(r[j]);
    std::nth_element(a.begin(), a.begin() + std::ptrdiff_t(a.size() / 2), a.end());
    const double c = 4.685 * std::max(1.4826 * a[a.size() / 2], 0.25 * double(thr));
    w.assign(r.size(), 0.0);
    for (std::size_t j = 0; j < r.size(); ++j) {
      const double u = r[j] / c;
      if (std::abs(u) < 1) w[j] = (1 - u * u) * (1 - u * u);
    }
    FitPlane(pts, near, w, n, d);
  }
}

// Points from every view's kept depths, on a grid sized for ~300k points in all; `depths` gets
// their depths in their views.
std::vector<ScenePoint> GatherScenePoints(const std::vector<View>& views, const std::vector<DepthNormal>& maps,
                                          const MvsOptions& opt, std::vector<float>& depths) {
  std::size_t total = 0;
  for (const auto& m : maps) total += m.valid;
  const int stride = std::max(1, int(std::ceil(std::sqrt(double(total) / 300000.0))));
  std::vector<ScenePoint> pts;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const View& v = views[i];
    const DepthNormal& m = maps[i];
    for (int row = 0; row < v.height; row += stride)
      for (int col = 0; col < v.width; col += stride) {
        const float z = m.depth.at(row, col);
        if (z <= 0) continue;
        const Eigen::Vector3f Xc = z * (v.Kinv * Eigen::Vector3f(float(col), float(row), 1.0f));
        const Eigen::Vector3f nc(m.normal.at(row, col, 0), m.normal.at(row, col, 1), m.normal.at(row, col, 2));
        const bool precise = m.cost.data.empty() || m.cost.at(row, col) <= float(opt.plane_fit_max_cost);
        pts.push_back({v.R.transpose() * (Xc - v.t), (v.R.transpose() * nc).normalized(), precise});
        depths.push_back(z);
      }
  }
  return pts;
}

// A point on plane (n, d): within thr of it, its normal within the normal tolerance.
struct InlierTest {
  float thr, cos_normal;
  bool operator()(const ScenePoint& p, const Eigen::Vector3f& n, float d) const {
    return std::abs(n.dot(p.X) + d) < thr && std::abs(n.dot(p.n)) > cos_normal;
  }
};

// RANSAC over what no plane has taken yet: hypotheses from three of the remaining points, scored
// on a subsample of them. Returns the best one's score (n, d set when it is positive).
std::size_t BestHypothesis(const std::vector<ScenePoint>& pts, const std::vector<std::size_t>& remaining,
                           const InlierTest& is_inlier, int iterations, std::mt19937& rng, Eigen::Vector3f& best_n,
                           float& best_d) {
  std::vector<std::size_t> probe;
  const std::size_t probe_n = std::min<std::size_t>(remaining.size(), 20000);
  std::uniform_int_distribution<std::size_t> pick(0, remaining.size() - 1);
  for (std::size_t k = 0; k < probe_n; ++k) probe.push_back(remaining[pick(rng)]);
  std::size_t best_score = 0;
  for (int it = 0; it < iterations; ++it) {
    const ScenePoint& a = pts[remaining[pick(rng)]];
    const ScenePoint& b = pts[remaining[pick(rng)]];
    const ScenePoint& c = pts[remaining[pick(rng)]];
    Eigen::Vector3f n = (b.X - a.X).cross(c.X - a.X);
    if (n.norm() < 1e-12f) continue;
    n.normalize();
    const float d = -n.dot(a.X);
    std::size_t score = 0;
    for (std::size_t k : probe) score += is_inlier(pts[k], n, d);
    if (score > best_score) {
      best_score = score;
      best_n = n;
      best_d = d;
    }
  }
  return best_score;
}

// Where the plane is: cells holding inliers, gaps up to plane_close (relative) closed, so a
// wall's sparse kept depths cover the wall but two table tops at one height stay apart. False
// when the cells would span an implausibly large area (a plane of stray points spread over the
// scene).
bool MaskPlane(const std::vector<ScenePoint>& pts, const std::vector<std::size_t>& inliers, const MvsOptions& opt,
               float scale, ScenePlane& plane) {
  float umin = 1e30f, vmin = 1e30f, umax = -1e30f, vmax = -1e30f;
  for (std::size_t k : inliers) {
    const float a = plane.u.dot(pts[k].X), b = plane.v.dot(pts[k].X);
    umin = std::min(umin, a), umax = std::max(umax, a), vmin = std::min(vmin, b), vmax = std::max(vmax, b);
  }
  plane.cell = float(opt.plane_cell) * scale;
  const int pad = int(std::ceil(opt.plane_close / opt.plane_cell)) + 1;
  plane.u0 = umin - float(pad) * plane.cell;
  plane.v0 = vmin - float(pad) * plane.cell;
  const int cols = int((umax - umin) / plane.cell) + 2 * pad + 1, rows = int((vmax - vmin) / plane.cell) + 2 * pad + 1;
  if (cols > 4000 || rows > 4000) return false;
  cv::Mat1b occupied(rows, cols, std::uint8_t(0));
  for (std::size_t k : inliers)
    occupied(int((plane.v.dot(pts[k].X) - plane.v0) / plane.cell), int((plane.u.dot(pts[k].X) - plane.u0) / plane.cell)) = 255;
  const int r = int(std::lround(opt.plane_close / opt.plane_cell / 2));
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  cv::morphologyEx(occupied, plane.mask, cv::MORPH_CLOSE, kernel);
  cv::dilate(plane.mask, plane.mask, cv::Mat());
  return true;
}

// Sequential RANSAC: planes are found and fitted on the precise points only (the kept depths of
// weak texture scatter by a percent of the depth, and where they lean on furniture against a
// wall they tilt its plane by a degree); where a plane lies is marked by all points on it.
std::vector<ScenePlane> SequentialPlanes(const std::vector<ScenePoint>& pts, const InlierTest& is_inlier, float scale,
                                         const MvsOptions& opt) {
  std::vector<ScenePlane> planes;
  std::vector<std::size_t> remaining, all_remaining(pts.size());
  std::iota(all_remaining.begin(), all_remaining.end(), std::size_t(0));
  for (std::size_t k = 0; k < pts.size(); ++k)
    if (pts[k].precise) remaining.push_back(k);
  const std::size_t min_support = std::size_t(opt.plane_min_share * double(remaining.size()));
  std::mt19937 rng(opt.seed * 7919u + 17u);
  while (int(planes.size()) < opt.max_planes && remaining.size() > min_support && remaining.size() >= 3) {
    Eigen::Vector3f best_n = Eigen::Vector3f::UnitZ();
    float best_d = 0;
    if (BestHypothesis(pts, remaining, is_inlier, opt.plane_ransac_iterations, rng, best_n, best_d) < 3) break;
    RobustRefit(pts, remaining, is_inlier.thr, is_inlier.cos_normal, best_n, best_d);
    std::size_t support = 0;
    for (std::size_t k : remaining) support += is_inlier(pts[k], best_n, best_d);
    if (support < min_support) break;
    std::vector<std::size_t> inliers;
    for (std::size_t k : all_remaining)
      if (is_inlier(pts[k], best_n, best_d)) inliers.push_back(k);
    ScenePlane plane;
    plane.n = best_n;
    plane.d = best_d;
    plane.u = best_n.unitOrthogonal();
    plane.v = best_n.cross(plane.u);
    if (!MaskPlane(pts, inliers, opt, scale, plane)) break;
    planes.push_back(std::move(plane));
    for (auto* set : {&remaining, &all_remaining}) {
      std::vector<std::size_t> rest;
      for (std::size_t k : *set)
        if (!is_inlier(pts[k], best_n, best_d)) rest.push_back(k);
      set->swap(rest);
    }
  }
  return planes;
}

// The horizontal planes of `planes` (floor, table tops) and the Manhattan walls in place of
// RANSAC's own. The largest plane is the floor when the cameras stand on its positive side,
// above it.
void UseManhattanWalls(const std::vector<View>& views, const std::vector<ScenePoint>& pts, float thr, float scale,
                       const MvsOptions& opt, std::vector<ScenePlane>& planes) {
  ScenePlane floor = planes.front();
  std::vector<Eigen::Vector3f> centers;
  for (const auto& v : views) centers.push_back(v.Center());
  int above = 0;
  for (const auto& c : centers) above += floor.n.dot(c) + floor.d > 0 ? 1 : -1;
  if (above < 0) floor.n = -floor.n, floor.d = -floor.d;
  const float cos15 = std::cos(15.0f * float(M_PI) / 180.0f);
  std::vector<ScenePlane> kept;
  for (auto& p : planes)
    if (std::abs(p.n.dot(floor.n)) > cos15) kept.push_back(std::move(p));  // horizontal ones
  const float cell = float(opt.plane_cell) * scale;
  for (auto& w : ManhattanWalls(pts, centers, floor, thr, cell, 0.06f * scale, opt.plane_inner_walls)) kept.push_back(std::move(w));
  planes.swap(kept);
}

}  // namespace

std::vector<ScenePlane> DetectScenePlanes(const std::vector<View>& views, const std::vector<DepthNormal>& maps,
                                          const MvsOptions& opt) {
  std::vector<float> depths;
  const std::vector<ScenePoint> pts = GatherScenePoints(views, maps, opt, depths);
  if (pts.size() < 1000) return {};
  std::nth_element(depths.begin(), depths.begin() + std::ptrdiff_t(depths.size() / 2), depths.end());
  const float scale = depths[depths.size() / 2];
  const InlierTest is_inlier{float(opt.plane_inlier_distance) * scale,
                             float(std::cos(opt.plane_max_normal_deg * M_PI / 180.0))};
  std::vector<ScenePlane> planes = SequentialPlanes(pts, is_inlier, scale, opt);
  if (opt.plane_manhattan_walls && !planes.empty()) UseManhattanWalls(views, pts, is_inlier.thr, scale, opt, planes);
  return planes;
}

}  // namespace metricsfm::dense
