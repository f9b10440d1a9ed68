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
// texture makes them exact) and the walls come from a Manhattan layout instead (ManhattanWalls):
// vertical, at the yaw where the precise vertical points pile up sharpest, each at the outermost
// level beyond the cameras whose precise inward-facing points cover at least half as much of the
// wall as the best level does. RANSAC's own walls were a degree off, pulled by the furniture that
// stands against them and by the walls' noisy depths.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <unordered_map>

#include <Eigen/Eigenvalues>

#include "mvs.hpp"

namespace metricsfm::dense {
namespace {

struct ScenePoint {
  Eigen::Vector3f X, n;  // world position and unit normal
  bool precise;          // matched with a low cost: texture, not a weakly textured wall's noise
};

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

// Manhattan walls: vertical planes perpendicular to the floor and to each other, one per
// direction that has a wall beyond every camera, bounded by the room's extent (0.2-99.8 % of the
// points along it, floor to the 99.5 % height). Skirting boards (up to `skirting` above the
// floor) stand proud of the wall and are left out of the placement.
std::vector<ScenePlane> ManhattanWalls(const std::vector<ScenePoint>& pts, const std::vector<Eigen::Vector3f>& centers,
                                       const ScenePlane& floor, float thr, float cell, float skirting) {
  std::vector<ScenePlane> walls;
  const Eigen::Vector3f up = floor.n;
  const Eigen::Vector3f e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  const float sin15 = std::sin(15.0f * float(M_PI) / 180.0f), cos15 = std::cos(15.0f * float(M_PI) / 180.0f);
  double c4 = 0, s4 = 0;
  for (const auto& p : pts) {
    if (!p.precise || std::abs(p.n.dot(up)) > sin15) continue;
    const double th = std::atan2(p.n.dot(e2), p.n.dot(e1));
    c4 += std::cos(4 * th), s4 += std::sin(4 * th);
  }
  if (c4 == 0 && s4 == 0) return walls;
  // The normals' yaw is a degree or two off (PatchMatch normals are noisy): refined to the yaw at
  // which the precise vertical points' positions along both axes pile up sharpest (walls and
  // the furniture aligned with them become thin peaks).
  float yaw = float(std::atan2(s4, c4) / 4);
  {
    std::vector<Eigen::Vector2f> xy;
    for (const auto& p : pts)
      if (p.precise && std::abs(p.n.dot(up)) < sin15) xy.emplace_back(e1.dot(p.X), e2.dot(p.X));
    float best_yaw = yaw;
    double best_sharp = -1;
    const float step = 0.05f * float(M_PI) / 180.0f;
    for (int k = -60; k <= 60; ++k) {
      const float y = yaw + float(k) * step, cy = std::cos(y), sy = std::sin(y);
      std::unordered_map<long long, int> h;
      for (const auto& q : xy) {
        const float u = cy * q.x() + sy * q.y(), v = -sy * q.x() + cy * q.y();
        ++h[(long long)std::floor(u / thr) * 2];
        ++h[(long long)std::floor(v / thr) * 2 + 1];
      }
      double sharp = 0;
      for (const auto& [key, n] : h) sharp += double(n) * double(n);
      if (sharp > best_sharp) best_sharp = sharp, best_yaw = y;
    }
    yaw = best_yaw;
  }
  const Eigen::Vector3f a0 = std::cos(yaw) * e1 + std::sin(yaw) * e2, a1 = up.cross(a0);
  // Room extent: percentiles of all points along the axes and up.
  auto percentile = [&](const Eigen::Vector3f& axis, double q) {
    std::vector<float> c;
    c.reserve(pts.size());
    for (const auto& p : pts) c.push_back(axis.dot(p.X));
    std::nth_element(c.begin(), c.begin() + std::ptrdiff_t(q * double(c.size() - 1)), c.end());
    return c[std::size_t(q * double(c.size() - 1))];
  };
  const float h_lo = -floor.d, h_hi = percentile(up, 0.995);
  for (const Eigen::Vector3f& d : {a0, Eigen::Vector3f(-a0), a1, Eigen::Vector3f(-a1)}) {
    float cam_max = -1e30f;
    for (const auto& c : centers) cam_max = std::max(cam_max, d.dot(c));
    // Skirting boards stand proud of the wall along its foot: points that low are left out.
    auto above_skirting = [&](const ScenePoint& p) { return up.dot(p.X) - h_lo > skirting; };
    std::vector<float> c;
    for (const auto& p : pts)
      if (p.precise && p.n.dot(-d) > cos15 && d.dot(p.X) > cam_max && above_skirting(p)) c.push_back(d.dot(p.X));
    if (c.size() < 50) continue;
    const float lo = cam_max, bin = thr;
    const int nb = std::min(100000, int((*std::max_element(c.begin(), c.end()) - lo) / bin) + 3);
    // Nothing is seen beyond a wall (but through doors and windows): its level is near the outer
    // edge (99 %) of everything seen that way.
    std::vector<float> all;
    for (const auto& p : pts)
      if (above_skirting(p)) all.push_back(d.dot(p.X));
    if (all.size() < 100) continue;
    std::nth_element(all.begin(), all.begin() + std::ptrdiff_t(0.99 * double(all.size() - 1)), all.end());
    const float outer = all[std::size_t(0.99 * double(all.size() - 1))];
    // Of the levels near that edge, the wall's is the one whose points spread over the most of
    // it (edges, sockets, posters, corners all over the wall); furniture against the wall is
    // local, stray points beyond it sparse.
    const Eigen::Vector3f along = up.cross(d).normalized();
    const float area_cell = 12 * cell;
    int peak = -1;
    std::size_t best = 0;
    const int i_lo = std::max(0, int((outer - 8 * thr - lo) / bin)), i_hi = std::min(nb, int((outer + 4 * thr - lo) / bin) + 1);
    std::vector<std::size_t> coverage(std::size_t(std::max(0, i_hi - i_lo)), 0);
    for (int i = i_lo; i < i_hi; ++i) {
      const float centre = lo + (float(i) + 0.5f) * bin;
      std::set<std::pair<int, int>> cells;
      std::map<std::pair<int, int>, int> count;
      for (const auto& p : pts) {
        if (!p.precise || p.n.dot(-d) < cos15 || !above_skirting(p)) continue;
        if (std::abs(d.dot(p.X) - centre) > 1.5f * bin) continue;
        const std::pair<int, int> key(int(std::floor(along.dot(p.X) / area_cell)), int(std::floor(up.dot(p.X) / area_cell)));
        if (++count[key] == 2) cells.insert(key);
      }
      coverage[std::size_t(i - i_lo)] = cells.size();
      best = std::max(best, cells.size());
    }
    // The outermost level covering at least half as much as the best one: things standing
    // flush against the wall (frames, boards) cover a lot of it a few centimetres in front.
    for (int i = i_hi - 1; i >= i_lo; --i)
      if (coverage[std::size_t(i - i_lo)] * 2 >= best) {
        peak = i;
        break;
      }
    if (best < 3) peak = -1;
    if (peak < 0) continue;
    // The level: median of the points within two bins of the peak.
    std::vector<float> near;
    const float centre = lo + (float(peak) + 0.5f) * bin;
    for (float v : c)
      if (std::abs(v - centre) <= 2 * bin) near.push_back(v);
    std::nth_element(near.begin(), near.begin() + std::ptrdiff_t(near.size() / 2), near.end());
    const float level = near[near.size() / 2];
    ScenePlane w;
    w.n = -d;           // facing into the room
    w.d = level;        // -d . X + level = 0
    // Each wall's own turn about up and level: a vertical plane refitted (a 2D line through the
    // points seen from above, Tukey weights) to the precise points near it, as the band narrows.
    for (float band : {3 * thr, 2 * thr, 2 * thr, 1.5f * thr, 1.5f * thr}) {
      double sw = 0, mu = 0, mv = 0;
      std::vector<std::pair<Eigen::Vector2d, double>> q;
      for (const auto& p : pts) {
        if (!p.precise || p.n.dot(w.n) < cos15 * 0.9f || !above_skirting(p)) continue;
        const float r = w.n.dot(p.X) + w.d;
        if (std::abs(r) > band) continue;
        const double t = r / band, wt = (1 - t * t) * (1 - t * t);
        const Eigen::Vector2d xy(a0.dot(p.X), a1.dot(p.X));
        q.emplace_back(xy, wt);
        sw += wt, mu += wt * xy.x(), mv += wt * xy.y();
      }
      if (q.size() < 30 || sw <= 0) break;
      const Eigen::Vector2d m(mu / sw, mv / sw);
      Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
      for (const auto& [xy, wt] : q) C += wt * (xy - m) * (xy - m).transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
      const Eigen::Vector2d n2 = es.eigenvectors().col(0);
      Eigen::Vector3f n = (float(n2.x()) * a0 + float(n2.y()) * a1).normalized();
      if (n.dot(w.n) < 0) n = -n;
      w.n = n;
      w.d = -n.dot(float(m.x()) * a0 + float(m.y()) * a1);
    }
    w.u = up.cross(w.n).normalized();
    w.v = up;
    const float u_lo = std::min(percentile(w.u, 0.002), percentile(w.u, 0.998)) - 2 * thr;
    const float u_hi = std::max(percentile(w.u, 0.002), percentile(w.u, 0.998)) + 2 * thr;
    w.cell = cell;
    w.u0 = u_lo;
    w.v0 = h_lo - 2 * thr;
    const int cols = std::max(1, int((u_hi - u_lo) / cell) + 1);
    const int rows = std::max(1, int((h_hi - h_lo) / cell) + 3);
    if (cols > 4000 || rows > 4000) continue;
    w.mask = cv::Mat1b(rows, cols, std::uint8_t(255));
    walls.push_back(std::move(w));
  }
  return walls;
}

}  // namespace

std::vector<ScenePlane> DetectScenePlanes(const std::vector<View>& views, const std::vector<DepthNormal>& maps,
                                          const MvsOptions& opt) {
  // Points from every view's kept depths, on a grid sized for ~300k points in all.
  std::size_t total = 0;
  for (const auto& m : maps) total += m.valid;
  const int stride = std::max(1, int(std::ceil(std::sqrt(double(total) / 300000.0))));
  std::vector<ScenePoint> pts;
  std::vector<float> depths;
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
  std::vector<ScenePlane> planes;
  if (pts.size() < 1000) return planes;
  std::nth_element(depths.begin(), depths.begin() + std::ptrdiff_t(depths.size() / 2), depths.end());
  const float scale = depths[depths.size() / 2];
  const float thr = float(opt.plane_inlier_distance) * scale;
  const float cos_normal = float(std::cos(opt.plane_max_normal_deg * M_PI / 180.0));
  // Planes are found and fitted on the precise points only (the kept depths of weak texture
  // scatter by a percent of the depth, and where they lean on furniture against a wall they tilt
  // its plane by a degree); where a plane lies is marked by all points on it.
  std::vector<std::size_t> remaining, all_remaining(pts.size());
  std::iota(all_remaining.begin(), all_remaining.end(), std::size_t(0));
  for (std::size_t k = 0; k < pts.size(); ++k)
    if (pts[k].precise) remaining.push_back(k);
  const std::size_t min_support = std::size_t(opt.plane_min_share * double(remaining.size()));
  std::mt19937 rng(opt.seed * 7919u + 17u);
  auto is_inlier = [&](const ScenePoint& p, const Eigen::Vector3f& n, float d) {
    return std::abs(n.dot(p.X) + d) < thr && std::abs(n.dot(p.n)) > cos_normal;
  };
  while (int(planes.size()) < opt.max_planes && remaining.size() > min_support && remaining.size() >= 3) {
    // Hypotheses scored on a subsample of what no plane has taken yet.
    std::vector<std::size_t> probe;
    const std::size_t probe_n = std::min<std::size_t>(remaining.size(), 20000);
    std::uniform_int_distribution<std::size_t> pick(0, remaining.size() - 1);
    for (std::size_t k = 0; k < probe_n; ++k) probe.push_back(remaining[pick(rng)]);
    Eigen::Vector3f best_n = Eigen::Vector3f::UnitZ();
    float best_d = 0;
    std::size_t best_score = 0;
    for (int it = 0; it < opt.plane_ransac_iterations; ++it) {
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
    if (best_score < 3) break;
    RobustRefit(pts, remaining, thr, cos_normal, best_n, best_d);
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
    // Where the plane is: cells holding inliers, gaps up to plane_close (relative) closed, so a
    // wall's sparse kept depths cover the wall but two table tops at one height stay apart.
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
    if (cols > 4000 || rows > 4000) break;  // a plane of stray points spread over the scene
    cv::Mat1b occupied(rows, cols, std::uint8_t(0));
    for (std::size_t k : inliers)
      occupied(int((plane.v.dot(pts[k].X) - plane.v0) / plane.cell), int((plane.u.dot(pts[k].X) - plane.u0) / plane.cell)) = 255;
    const int r = int(std::lround(opt.plane_close / opt.plane_cell / 2));
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
    cv::morphologyEx(occupied, plane.mask, cv::MORPH_CLOSE, kernel);
    cv::dilate(plane.mask, plane.mask, cv::Mat());
    planes.push_back(std::move(plane));
    for (auto* set : {&remaining, &all_remaining}) {
      std::vector<std::size_t> rest;
      for (std::size_t k : *set)
        if (!is_inlier(pts[k], best_n, best_d)) rest.push_back(k);
      set->swap(rest);
    }
  }
  if (opt.plane_manhattan_walls && !planes.empty()) {
    // The largest plane is the floor when the cameras stand on its positive side, above it.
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
    for (auto& w : ManhattanWalls(pts, centers, floor, thr, float(opt.plane_cell) * scale, 0.06f * scale)) kept.push_back(std::move(w));
    planes.swap(kept);
  }
  return planes;
}

}  // namespace metricsfm::dense
