// The Manhattan walls of the scene planes: vertical, at the yaw where the precise vertical
// points pile up sharpest (or at the yaw of the smallest rectangle holding the room's points,
// where walls placed there hold more points), each at the outermost level beyond the cameras
// whose precise inward-facing points cover at least half as much of the wall as the best level
// does.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "scene_planes_internal.hpp"

namespace metricsfm::dense {
namespace {

// The q-quantile of all points' coordinates along `axis`.
float Percentile(const std::vector<ScenePoint>& pts, const Eigen::Vector3f& axis, double q) {
  std::vector<float> c;
  c.reserve(pts.size());
  for (const auto& p : pts) c.push_back(axis.dot(p.X));
  std::nth_element(c.begin(), c.begin() + std::ptrdiff_t(q * double(c.size() - 1)), c.end());
  return c[std::size_t(q * double(c.size() - 1))];
}

// The walls' yaw about up (from e1 towards e2) from the precise vertical points' normals, modulo
// 90 degrees (averaged as 4 theta); nullopt when there are none.
std::optional<float> NormalsYaw(const std::vector<ScenePoint>& pts, const Eigen::Vector3f& up, const Eigen::Vector3f& e1,
                                const Eigen::Vector3f& e2, float sin15) {
  double c4 = 0, s4 = 0;
  for (const auto& p : pts) {
    if (!p.precise || std::abs(p.n.dot(up)) > sin15) continue;
    const double th = std::atan2(p.n.dot(e2), p.n.dot(e1));
    c4 += std::cos(4 * th), s4 += std::sin(4 * th);
  }
  if (c4 == 0 && s4 == 0) return std::nullopt;
  return float(std::atan2(s4, c4) / 4);
}

// The normals' yaw is a degree or two off (PatchMatch normals are noisy): refined to the yaw
// within 3 degrees at which the precise vertical points' positions along both axes pile up
// sharpest (walls and the furniture aligned with them become thin peaks).
float SharpestYaw(const std::vector<ScenePoint>& pts, const Eigen::Vector3f& up, const Eigen::Vector3f& e1,
                  const Eigen::Vector3f& e2, float yaw, float thr, float sin15) {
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
  return best_yaw;
}

// Of the levels (bins of thr from `lo` along d) near the outer edge `outer` of everything seen
// that way, the wall's is the one whose points spread over the most of it (edges, sockets,
// posters, corners all over the wall); furniture against the wall is local, stray points beyond
// it sparse. Returns the outermost level covering at least half as much as the best one (things
// standing flush against the wall, frames, boards, cover a lot of it a few centimetres in
// front), or -1 when none covers enough.
int WallLevelBin(const std::vector<ScenePoint>& pts, const Eigen::Vector3f& d, const WallFrame& f, float lo, int nb,
                 float outer) {
  const float bin = f.thr;
  const Eigen::Vector3f along = f.up.cross(d).normalized();
  const float area_cell = 12 * f.cell;
  int peak = -1;
  std::size_t best = 0;
  const int i_lo = std::max(0, int((outer - 8 * f.thr - lo) / bin)), i_hi = std::min(nb, int((outer + 4 * f.thr - lo) / bin) + 1);
  std::vector<std::size_t> coverage(std::size_t(std::max(0, i_hi - i_lo)), 0);
  for (int i = i_lo; i < i_hi; ++i) {
    const float centre = lo + (float(i) + 0.5f) * bin;
    std::set<std::pair<int, int>> cells;
    std::map<std::pair<int, int>, int> count;
    for (const auto& p : pts) {
      if (!p.precise || p.n.dot(-d) < f.cos15 || !f.AboveSkirting(p)) continue;
      if (std::abs(d.dot(p.X) - centre) > 1.5f * bin) continue;
      const std::pair<int, int> key(int(std::floor(along.dot(p.X) / area_cell)), int(std::floor(f.up.dot(p.X) / area_cell)));
      if (++count[key] == 2) cells.insert(key);
    }
    coverage[std::size_t(i - i_lo)] = cells.size();
    best = std::max(best, cells.size());
  }
  for (int i = i_hi - 1; i >= i_lo; --i)
    if (coverage[std::size_t(i - i_lo)] * 2 >= best) {
      peak = i;
      break;
    }
  if (best < 3) peak = -1;
  return peak;
}

// Each wall's own turn about up and level: a vertical plane refitted (a 2D line through the
// points seen from above, Tukey weights) to the precise points near it, as the band narrows.
void RefitWall(const std::vector<ScenePoint>& pts, const WallFrame& f, ScenePlane& w) {
  const float thr = f.thr;
  for (float band : {3 * thr, 2 * thr, 2 * thr, 1.5f * thr, 1.5f * thr}) {
    double sw = 0, mu = 0, mv = 0;
    std::vector<std::pair<Eigen::Vector2d, double>> q;
    for (const auto& p : pts) {
      if (!p.precise || p.n.dot(w.n) < f.cos15 * 0.9f || !f.AboveSkirting(p)) continue;
      const float r = w.n.dot(p.X) + w.d;
      if (std::abs(r) > band) continue;
      const double t = r / band, wt = (1 - t * t) * (1 - t * t);
      const Eigen::Vector2d xy(f.a0.dot(p.X), f.a1.dot(p.X));
      q.emplace_back(xy, wt);
      sw += wt, mu += wt * xy.x(), mv += wt * xy.y();
    }
    if (q.size() < 30 || sw <= 0) break;
    const Eigen::Vector2d m(mu / sw, mv / sw);
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (const auto& [xy, wt] : q) C += wt * (xy - m) * (xy - m).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    const Eigen::Vector2d n2 = es.eigenvectors().col(0);
    Eigen::Vector3f n = (float(n2.x()) * f.a0 + float(n2.y()) * f.a1).normalized();
    if (n.dot(w.n) < 0) n = -n;
    w.n = n;
    w.d = -n.dot(float(m.x()) * f.a0 + float(m.y()) * f.a1);
  }
}

// The wall's bounds: the room's extent along it (0.2-99.8 % of the points) and its height
// range, all cells occupied. False when that is implausibly large.
bool BoundWall(const std::vector<ScenePoint>& pts, const WallFrame& f, ScenePlane& w) {
  const float thr = f.thr;
  w.u = f.up.cross(w.n).normalized();
  w.v = f.up;
  const float u_lo = std::min(Percentile(pts, w.u, 0.002), Percentile(pts, w.u, 0.998)) - 2 * thr;
  const float u_hi = std::max(Percentile(pts, w.u, 0.002), Percentile(pts, w.u, 0.998)) + 2 * thr;
  w.cell = f.cell;
  w.u0 = u_lo;
  w.v0 = f.h_lo - 2 * thr;
  const int cols = std::max(1, int((u_hi - u_lo) / f.cell) + 1);
  const int rows = std::max(1, int((f.h_hi - f.h_lo) / f.cell) + 3);
  if (cols > 4000 || rows > 4000) return false;
  w.mask = cv::Mat1b(rows, cols, std::uint8_t(255));
  return true;
}

// The wall facing into the room from direction d (outward from the cameras), at the outermost
// well-covered level beyond every camera; nullopt when too few points lie that way.
std::optional<ScenePlane> WallTowards(const std::vector<ScenePoint>& pts, const std::vector<Eigen::Vector3f>& centers,
                                      const Eigen::Vector3f& d, const WallFrame& f) {
  float cam_max = -1e30f;
  for (const auto& c : centers) cam_max = std::max(cam_max, d.dot(c));
  std::vector<float> c;
  for (const auto& p : pts)
    if (p.precise && p.n.dot(-d) > f.cos15 && d.dot(p.X) > cam_max && f.AboveSkirting(p)) c.push_back(d.dot(p.X));
  if (c.size() < 50) return std::nullopt;
  const float lo = cam_max, bin = f.thr;
  const int nb = std::min(100000, int((*std::max_element(c.begin(), c.end()) - lo) / bin) + 3);
  // Nothing is seen beyond a wall (but through doors and windows): its level is near the outer
  // edge (99 %) of everything seen that way.
  std::vector<float> all;
  for (const auto& p : pts)
    if (f.AboveSkirting(p)) all.push_back(d.dot(p.X));
  if (all.size() < 100) return std::nullopt;
  std::nth_element(all.begin(), all.begin() + std::ptrdiff_t(0.99 * double(all.size() - 1)), all.end());
  const float outer = all[std::size_t(0.99 * double(all.size() - 1))];
  const int peak = WallLevelBin(pts, d, f, lo, nb, outer);
  if (peak < 0) return std::nullopt;
  // The level: median of the points within two bins of the peak.
  std::vector<float> near;
  const float centre = lo + (float(peak) + 0.5f) * bin;
  for (float v : c)
    if (std::abs(v - centre) <= 2 * bin) near.push_back(v);
  std::nth_element(near.begin(), near.begin() + std::ptrdiff_t(near.size() / 2), near.end());
  const float level = near[near.size() / 2];
  ScenePlane w;
  w.n = -d;      // facing into the room
  w.d = level;   // -d . X + level = 0
  RefitWall(pts, f, w);
  if (!BoundWall(pts, f, w)) return std::nullopt;
  return w;
}

// The area of the rectangle at `yaw` holding the middle 98 % of the points' plan positions along
// both of its axes (the extremes are what openings and wrong depths show beyond the walls).
double RectangleArea(const std::vector<Eigen::Vector2f>& xy, float yaw) {
  const float cy = std::cos(yaw), sy = std::sin(yaw);
  std::vector<float> u(xy.size()), v(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i) {
    u[i] = cy * xy[i].x() + sy * xy[i].y();
    v[i] = -sy * xy[i].x() + cy * xy[i].y();
  }
  auto span = [](std::vector<float>& c) {
    const auto lo = std::ptrdiff_t(0.01 * double(c.size() - 1)), hi = std::ptrdiff_t(0.99 * double(c.size() - 1));
    std::nth_element(c.begin(), c.begin() + lo, c.end());
    const float a = c[std::size_t(lo)];
    std::nth_element(c.begin(), c.begin() + hi, c.end());
    return double(c[std::size_t(hi)] - a);
  };
  return span(u) * span(v);
}

// The plan positions (along e1, e2) of the points above the skirting, at most ~50k of them.
std::vector<Eigen::Vector2f> PlanPositions(const std::vector<ScenePoint>& pts, const WallFrame& f, const Eigen::Vector3f& e1,
                                           const Eigen::Vector3f& e2) {
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / 50000);
  std::vector<Eigen::Vector2f> xy;
  for (std::size_t i = 0; i < pts.size(); i += stride)
    if (f.AboveSkirting(pts[i])) xy.emplace_back(e1.dot(pts[i].X), e2.dot(pts[i].X));
  return xy;
}

// The yaw (modulo 90 degrees, half-degree steps) of the smallest rectangle holding the room's
// points: walls bound what is seen, furniture stands at any angle inside them.
float MinimumAreaYaw(const std::vector<Eigen::Vector2f>& xy) {
  float best_yaw = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 180; ++k) {
    const float yaw = float(k) * 0.5f * float(M_PI) / 180.0f;
    const double a = RectangleArea(xy, yaw);
    if (a < best) best = a, best_yaw = yaw;
  }
  return best_yaw;
}

// The difference of two yaws modulo 90 degrees, in radians (0 to 45 degrees).
float YawDifference(float a, float b) {
  const float q = float(M_PI) / 2;
  const float d = std::fmod(std::abs(a - b), q);
  return std::min(d, q - d);
}

// The walls at `yaw`, one towards each of the four directions that has one.
std::vector<ScenePlane> WallsAtYaw(const std::vector<ScenePoint>& pts, const std::vector<Eigen::Vector3f>& centers, float yaw,
                                   const Eigen::Vector3f& e1, const Eigen::Vector3f& e2, WallFrame f) {
  f.a0 = std::cos(yaw) * e1 + std::sin(yaw) * e2;
  f.a1 = f.up.cross(f.a0);
  std::vector<ScenePlane> walls;
  for (const Eigen::Vector3f& d : {f.a0, Eigen::Vector3f(-f.a0), f.a1, Eigen::Vector3f(-f.a1)})
    if (std::optional<ScenePlane> w = WallTowards(pts, centers, d, f)) walls.push_back(std::move(*w));
  return walls;
}

// How many points above the skirting lie on the walls (within 1.5 thr of one, whatever their
// normals): walls at the room's yaw hold their own points, walls turned from it only cut them.
std::size_t WallSupport(const std::vector<ScenePoint>& pts, const std::vector<ScenePlane>& walls, const WallFrame& f) {
  std::size_t n = 0;
  for (const auto& p : pts) {
    if (!f.AboveSkirting(p)) continue;
    for (const auto& w : walls)
      if (std::abs(w.n.dot(p.X) + w.d) < 1.5f * f.thr) {
        ++n;
        break;
      }
  }
  return n;
}

}  // namespace

// The walls in turn: the yaw first, then one wall towards each of the four directions. The yaw
// is the precise vertical points' normals', refined where their positions pile up sharpest. Where
// furniture set at an angle holds most of those points (a plain wall's own are few and their
// normals noise), that yaw is the furniture's; the smallest rectangle holding the room's points
// (walls bound what is seen) gives a second yaw, and the walls holding more points win. The
// rectangle alone would turn a corner seen from inside (two walls: an L) to its diagonal. The
// walls inside the four (InnerWalls) follow.
std::vector<ScenePlane> ManhattanWalls(const std::vector<ScenePoint>& pts, const std::vector<Eigen::Vector3f>& centers,
                                       const ScenePlane& floor, float thr, float cell, float skirting, bool inner_walls) {
  const Eigen::Vector3f up = floor.n;
  const Eigen::Vector3f e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  const float sin15 = std::sin(15.0f * float(M_PI) / 180.0f), cos15 = std::cos(15.0f * float(M_PI) / 180.0f);
  const std::optional<float> normals_yaw = NormalsYaw(pts, up, e1, e2, sin15);
  if (!normals_yaw) return {};
  WallFrame f;
  f.up = up;
  f.h_lo = -floor.d;
  f.h_hi = Percentile(pts, up, 0.995);
  f.thr = thr;
  f.cell = cell;
  f.skirting = skirting;
  f.cos15 = cos15;
  float yaw = SharpestYaw(pts, up, e1, e2, *normals_yaw, thr, sin15);
  std::vector<ScenePlane> walls = WallsAtYaw(pts, centers, yaw, e1, e2, f);
  const std::vector<Eigen::Vector2f> xy = PlanPositions(pts, f, e1, e2);
  const float area_yaw = xy.size() < 1000 ? yaw : MinimumAreaYaw(xy);
  if (YawDifference(yaw, area_yaw) >= 0.5f * float(M_PI) / 180.0f) {
    // The smallest rectangle's yaw as it is, and sharpened: sharpening from there can be drawn to
    // furniture at a slight angle as it can from the normals (a room 2 degrees off its walls).
    std::size_t support = WallSupport(pts, walls, f);
    for (const float other_yaw : {area_yaw, SharpestYaw(pts, up, e1, e2, area_yaw, thr, sin15)}) {
      std::vector<ScenePlane> other = WallsAtYaw(pts, centers, other_yaw, e1, e2, f);
      const std::size_t other_support = WallSupport(pts, other, f);
      if (other_support > support) walls.swap(other), yaw = other_yaw, support = other_support;
    }
  }
  if (!inner_walls) return walls;
  f.a0 = std::cos(yaw) * e1 + std::sin(yaw) * e2;
  f.a1 = f.up.cross(f.a0);
  for (auto& w : InnerWalls(pts, f, walls)) walls.push_back(std::move(w));
  return walls;
}

}  // namespace metricsfm::dense
