// The walls inside the Manhattan walls: the faces of what stands on the floor and rises most of
// the way up what is seen (the inner corner of an L-shaped room, a chimney breast, a tall
// cupboard). The Manhattan layout gives each direction its outermost wall only, so a uniform
// face in front of one had no plane of its own and the fill gave it the outer wall's depth
// behind: points inside the solid corner, and the face itself left nearly empty.
//
// A face shows twice: precise points facing the room pile up at its level (its edges, its
// skirting's top, what hangs on it), and the floor's points end along it, as they end along a
// wall (nothing is seen behind it). Furniture that is low (a bed, a sofa: the floor also ends
// at its foot) is told apart by its points' height. Each face is bounded to the stretch where
// the floor ends at it, reaching to a wall it nearly meets, and to its points' height.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "scene_planes_internal.hpp"

namespace metricsfm::dense {
namespace {

// Which plan cells (along a0, a1; f.cell square) hold a point of the floor.
struct FloorGrid {
  float u0 = 0, v0 = 0, cell = 1;
  int cols = 0, rows = 0;
  std::vector<std::uint8_t> occupied;
  bool At(const Eigen::Vector2f& p) const {
    const int c = int(std::floor((p.x() - u0) / cell)), r = int(std::floor((p.y() - v0) / cell));
    return c >= 0 && r >= 0 && c < cols && r < rows && occupied[std::size_t(r) * std::size_t(cols) + std::size_t(c)] != 0;
  }
};

std::optional<FloorGrid> FloorOccupancy(const std::vector<ScenePoint>& pts, const WallFrame& f) {
  std::vector<Eigen::Vector2f> xy;
  for (const auto& p : pts)
    if (std::abs(f.up.dot(p.X) - f.h_lo) < 3 * f.thr && p.n.dot(f.up) > f.cos15) xy.emplace_back(f.a0.dot(p.X), f.a1.dot(p.X));
  if (xy.size() < 1000) return std::nullopt;
  FloorGrid g;
  g.cell = f.cell;
  Eigen::Vector2f lo = xy.front(), hi = xy.front();
  for (const auto& q : xy) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  g.u0 = lo.x(), g.v0 = lo.y();
  g.cols = int((hi.x() - lo.x()) / g.cell) + 1;
  g.rows = int((hi.y() - lo.y()) / g.cell) + 1;
  if (g.cols > 4000 || g.rows > 4000) return std::nullopt;
  g.occupied.assign(std::size_t(g.cols) * std::size_t(g.rows), 0);
  for (const auto& q : xy) {
    const int c = std::min(g.cols - 1, int((q.x() - g.u0) / g.cell)), r = std::min(g.rows - 1, int((q.y() - g.v0) / g.cell));
    g.occupied[std::size_t(r) * std::size_t(g.cols) + std::size_t(c)] = 1;
  }
  return g;
}

// The level along d of the outer wall facing back from d (its points at d . X = level).
std::optional<float> OuterLevel(const std::vector<ScenePlane>& outer, const Eigen::Vector3f& d) {
  for (const auto& w : outer)
    if (w.n.dot(d) < -0.9f) return w.d;
  return std::nullopt;
}

// A face towards d: its level, the stretch of u (up x its normal) where the floor ends at it.
struct Face {
  float level = 0, t0 = 0, t1 = 0;
};

// The longest stretch along u at `level` where the floor's points reach the level from the room's
// side and none lie just behind it, gaps of up to three cells bridged; nullopt under ten cells.
std::optional<Face> FloorEdge(const FloorGrid& g, const WallFrame& f, const Eigen::Vector3f& d, const Eigen::Vector3f& u,
                              float level) {
  const Eigen::Vector2f d2(d.dot(f.a0), d.dot(f.a1)), u2(u.dot(f.a0), u.dot(f.a1));
  float t_lo = 1e30f, t_hi = -1e30f;
  for (const float cu : {g.u0, g.u0 + float(g.cols) * g.cell})
    for (const float cv : {g.v0, g.v0 + float(g.rows) * g.cell}) {
      const float t = u2.dot(Eigen::Vector2f(cu, cv));
      t_lo = std::min(t_lo, t), t_hi = std::max(t_hi, t);
    }
  const int n = int((t_hi - t_lo) / g.cell) + 1;
  auto edge = [&](int i) {
    const Eigen::Vector2f at = (t_lo + (float(i) + 0.5f) * g.cell) * u2;
    bool front = false, behind = false;
    for (int q = 1; q <= 3; ++q) front = front || g.At(at + (level - float(q) * g.cell) * d2);
    for (int q = 2; q <= 5; ++q) behind = behind || g.At(at + (level + float(q) * g.cell) * d2);
    return front && !behind;
  };
  int best_len = 0, best_start = 0, start = -1, last = -1;
  for (int i = 0; i <= n + 4; ++i) {
    if (i < n && edge(i)) {
      if (start < 0) start = i;
      last = i;
    } else if (start >= 0 && i - last > 3) {
      if (last - start + 1 > best_len) best_len = last - start + 1, best_start = start;
      start = -1;
    }
  }
  if (best_len < 10) return std::nullopt;
  return Face{level, t_lo + float(best_start) * g.cell, t_lo + float(best_start + best_len) * g.cell};
}

// The q-quantile of v (reordered).
float Quantile(std::vector<float>& v, double q) {
  const auto k = std::ptrdiff_t(q * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[std::size_t(k)];
}

// The face's plane, facing into the room: its level the median of its points', its stretch
// reaching a perpendicular outer wall it stops short of by under six cells, its height up to
// its points' (the room's top when they reach near it).
ScenePlane FacePlane(const Face& face, const std::vector<float>& levels, std::vector<float> heights, const WallFrame& f,
                     const Eigen::Vector3f& d, const std::vector<ScenePlane>& outer) {
  std::vector<float> lv = levels;
  ScenePlane w;
  w.n = -d;
  w.d = Quantile(lv, 0.5);
  w.u = f.up.cross(w.n).normalized();
  w.v = f.up;
  w.cell = f.cell;
  float t0 = face.t0 - 2 * f.cell, t1 = face.t1 + 2 * f.cell;
  if (const auto lo = OuterLevel(outer, -w.u); lo && t0 + *lo < 6 * f.cell && t0 + *lo > -2 * f.cell) t0 = -*lo - 2 * f.thr;
  if (const auto hi = OuterLevel(outer, w.u); hi && *hi - t1 < 6 * f.cell && *hi - t1 > -2 * f.cell) t1 = *hi + 2 * f.thr;
  const float room = f.h_hi - f.h_lo, top = Quantile(heights, 0.98);
  const float h_top = top > 0.85f * room ? f.h_hi : f.h_lo + top + f.cell;
  w.u0 = t0;
  w.v0 = f.h_lo - 2 * f.thr;
  const int cols = std::max(1, int((t1 - t0) / f.cell) + 1), rows = std::max(1, int((h_top - w.v0) / f.cell) + 3);
  w.mask = cv::Mat1b(std::min(rows, 4000), std::min(cols, 4000), std::uint8_t(255));
  return w;
}

// The faces towards d between the outer walls at `near` (behind the room, along d) and `far`.
void FacesTowards(const std::vector<ScenePoint>& pts, const WallFrame& f, const FloorGrid& g, const Eigen::Vector3f& d,
                  float near, float far, const std::vector<ScenePlane>& outer, std::vector<ScenePlane>& faces) {
  const Eigen::Vector3f u = f.up.cross(-d).normalized();
  const float lo = near + 20 * f.thr, hi = far - 20 * f.thr;
  if (hi <= lo) return;
  std::vector<const ScenePoint*> facing;
  for (const auto& p : pts) {
    const float c = d.dot(p.X);
    if (p.precise && p.n.dot(-d) > f.cos15 && f.AboveSkirting(p) && c > lo && c < hi) facing.push_back(&p);
  }
  const int nb = std::min(100000, int((hi - lo) / f.thr) + 1);
  std::vector<int> bins(std::size_t(nb), 0);
  for (const auto* p : facing) ++bins[std::size_t(std::min(nb - 1, int((d.dot(p->X) - lo) / f.thr)))];
  std::vector<std::pair<int, int>> peaks;  // (count over three bins, bin)
  for (int i = 1; i + 1 < nb; ++i) {
    const int c = bins[std::size_t(i - 1)] + bins[std::size_t(i)] + bins[std::size_t(i + 1)];
    if (c >= 30 && bins[std::size_t(i)] >= bins[std::size_t(i - 1)] && bins[std::size_t(i)] > bins[std::size_t(i + 1)])
      peaks.emplace_back(c, i);
  }
  std::sort(peaks.rbegin(), peaks.rend());
  std::vector<Face> kept;
  for (const auto& [count, bin] : peaks) {
    const float level = lo + (float(bin) + 0.5f) * f.thr;
    const std::optional<Face> face = FloorEdge(g, f, d, u, level);
    if (!face) continue;
    const bool repeats = std::any_of(kept.begin(), kept.end(), [&](const Face& k) {
      return std::abs(k.level - level) < 10 * f.thr && k.t0 < face->t1 && face->t0 < k.t1;
    });
    if (repeats) continue;
    std::vector<float> levels, heights;
    for (const auto* p : facing) {
      const float t = u.dot(p->X);
      if (std::abs(d.dot(p->X) - level) < 1.5f * f.thr && t > face->t0 - 3 * f.cell && t < face->t1 + 3 * f.cell)
        levels.push_back(d.dot(p->X)), heights.push_back(f.up.dot(p->X) - f.h_lo);
    }
    if (levels.size() < 20) continue;
    std::vector<float> h = heights;
    if (Quantile(h, 0.95) < 0.6f * (f.h_hi - f.h_lo)) continue;  // low furniture: the floor ends at its foot too
    kept.push_back(*face);
    faces.push_back(FacePlane(*face, levels, heights, f, d, outer));
  }
}

}  // namespace

std::vector<ScenePlane> InnerWalls(const std::vector<ScenePoint>& pts, const WallFrame& f,
                                   const std::vector<ScenePlane>& outer) {
  std::vector<ScenePlane> faces;
  const std::optional<FloorGrid> g = FloorOccupancy(pts, f);
  if (!g) return faces;
  for (const Eigen::Vector3f& d : {f.a0, Eigen::Vector3f(-f.a0), f.a1, Eigen::Vector3f(-f.a1)}) {
    const std::optional<float> far = OuterLevel(outer, d), back = OuterLevel(outer, -d);
    if (far && back) FacesTowards(pts, f, *g, d, -*back, *far, outer, faces);
  }
  return faces;
}

}  // namespace metricsfm::dense
