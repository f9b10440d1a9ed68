// The floor outline: the bounding rectangle is cut by the lines of the walls inside it into a grid
// of cells. A group of cells is cut away from the room when nothing of the room shows in it (no
// floor, ceiling or furniture: a cell the cameras saw into has some) and walls close it off from
// the rest of the room on every side where it meets it. Both are needed: an unseen corner behind
// furniture has no points but no wall in front of it, and a tall shelf has a wall-like front but
// the floor and its own boards show behind its ends. The outline is then the boundary of the cells
// left, which is rectangular when no group qualifies.
#include "outline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>

namespace metricsfm::measure_internal {
namespace {

constexpr double kMinCell = 0.3;     // m: inner walls nearer than this to a bounding line add no line
constexpr double kOnLine = 0.1;      // m: walls this close to a line stand on it
constexpr double kShrink = 0.15;     // m: points this close to a cell's edge are not counted (walls' spill)
constexpr double kEmptyShare = 0.05; // a cell holding under this share of the room's mean density is empty
constexpr double kClosed = 0.7;      // share of a cell's side that walls must cover to close it off
constexpr double kCornerGap = 0.2;   // m: a wall's segment stops this short of the corners it meets
constexpr double kStep = 0.1;        // m: a side's closure is read in steps this long ...
constexpr int kMinVertical = 3;      // ... each closed by a wall's extent or this many vertical points on the line

struct Line {
  double at = 0;
  int bound = -1;   // the bounding wall's id on a bounding line
  bool outer = false;
};

struct Grid {
  std::array<std::vector<Line>, 2> lines;  // along u (axis 0) and v (axis 1), sorted
  int nu = 0, nv = 0;
  std::vector<int> count;     // evidence per cell, row-major by v: count[j * nu + i]
  std::vector<char> inside;
  int Index(int i, int j) const { return j * nu + i; }
};

std::vector<Line> LinesAlong(const OutlineInputs& in, int axis) {
  std::vector<double> inner;
  for (const auto& w : in.walls)
    if (w.axis == axis && w.offset > in.lo[axis] + kMinCell && w.offset < in.hi[axis] - kMinCell) inner.push_back(w.offset);
  std::sort(inner.begin(), inner.end());
  std::vector<Line> lines{{in.lo[axis], -1, true}};
  for (double x : inner)
    if (x - lines.back().at > kOnLine) lines.push_back({x, -1, false});
  if (in.hi[axis] - lines.back().at < kMinCell && lines.size() > 1) lines.pop_back();
  lines.push_back({in.hi[axis], -1, true});
  return lines;
}

// The share of [s0, s1] on the line `at` (axis `axis`) that walls close: in steps of kStep, where
// a wall's extent reaches or vertical surfaces stand on the line (kMinVertical points).
double Coverage(const OutlineInputs& in, int axis, double at, double s0, double s1) {
  const int steps = std::max(1, static_cast<int>(std::ceil((s1 - s0) / kStep)));
  const double step = (s1 - s0) / steps;
  std::vector<int> points(static_cast<std::size_t>(steps), 0);
  for (const auto& w : in.walls) {
    if (w.axis != axis || std::abs(w.offset - at) > kOnLine) continue;
    for (int k = 0; k < steps; ++k) {
      const double centre = s0 + (k + 0.5) * step;
      if (centre >= w.lo - kCornerGap && centre <= w.hi + kCornerGap) points[static_cast<std::size_t>(k)] = kMinVertical;
    }
  }
  for (const auto& p : in.vertical) {
    const double off = axis == 0 ? p.x() : p.y(), along = axis == 0 ? p.y() : p.x();
    if (std::abs(off - at) > kOnLine || along < s0 || along >= s1) continue;
    ++points[static_cast<std::size_t>(std::min(steps - 1, static_cast<int>((along - s0) / step)))];
  }
  const auto closed = std::count_if(points.begin(), points.end(), [](int n) { return n >= kMinVertical; });
  return static_cast<double>(closed) / steps;
}

// How far in from the edges of the i-th cell between `lines` points are counted: kShrink, or a
// quarter of a narrow cell.
double Margin(const std::vector<Line>& lines, int i) {
  return std::min(kShrink, 0.25 * (lines[static_cast<std::size_t>(i) + 1].at - lines[static_cast<std::size_t>(i)].at));
}

void CountEvidence(const OutlineInputs& in, Grid& g) {
  g.count.assign(static_cast<std::size_t>(g.nu * g.nv), 0);
  auto cell_of = [](const std::vector<Line>& lines, double x) {
    const auto it = std::upper_bound(lines.begin(), lines.end(), x, [](double v, const Line& l) { return v < l.at; });
    return static_cast<int>(it - lines.begin()) - 1;
  };
  for (const auto& p : in.evidence) {
    const int i = cell_of(g.lines[0], p.x()), j = cell_of(g.lines[1], p.y());
    if (i < 0 || j < 0 || i >= g.nu || j >= g.nv) continue;
    const double su = Margin(g.lines[0], i), sv = Margin(g.lines[1], j);
    const auto ui = static_cast<std::size_t>(i), vj = static_cast<std::size_t>(j);
    if (p.x() < g.lines[0][ui].at + su || p.x() > g.lines[0][ui + 1].at - su || p.y() < g.lines[1][vj].at + sv ||
        p.y() > g.lines[1][vj + 1].at - sv)
      continue;
    ++g.count[static_cast<std::size_t>(g.Index(i, j))];
  }
}

// Cells whose shrunk area holds under kEmptyShare of the room's mean evidence density.
std::vector<char> EmptyCells(const OutlineInputs& in, const Grid& g) {
  const double area = (in.hi[0] - in.lo[0]) * (in.hi[1] - in.lo[1]);
  long total = 0;
  for (int c : g.count) total += c;
  const double density = area > 0 ? static_cast<double>(total) / area : 0;
  std::vector<char> empty(g.count.size(), 0);
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) {
      const auto ui = static_cast<std::size_t>(i), vj = static_cast<std::size_t>(j);
      const double du = g.lines[0][ui + 1].at - g.lines[0][ui].at, dv = g.lines[1][vj + 1].at - g.lines[1][vj].at;
      const double shrunk = (du - 2 * Margin(g.lines[0], i)) * (dv - 2 * Margin(g.lines[1], j));
      empty[static_cast<std::size_t>(g.Index(i, j))] = g.count[static_cast<std::size_t>(g.Index(i, j))] < kEmptyShare * density * shrunk;
    }
  return empty;
}

constexpr int kDi[4] = {0, 1, 0, -1}, kDj[4] = {-1, 0, 1, 0};  // below, right, above, left

// Whether the side `dir` of cell (i, j) is closed off by walls.
bool SideClosed(const OutlineInputs& in, const Grid& g, int i, int j, int dir) {
  const auto ui = static_cast<std::size_t>(i), vj = static_cast<std::size_t>(j);
  if (dir == 0 || dir == 2) {
    const double at = g.lines[1][vj + (dir == 2)].at;
    return Coverage(in, 1, at, g.lines[0][ui].at, g.lines[0][ui + 1].at) >= kClosed;
  }
  const double at = g.lines[0][ui + (dir == 1)].at;
  return Coverage(in, 0, at, g.lines[1][vj].at, g.lines[1][vj + 1].at) >= kClosed;
}

bool InsideConnected(const Grid& g) {
  std::vector<char> seen(g.inside.size(), 0);
  std::deque<int> queue;
  int inside = 0;
  for (std::size_t c = 0; c < g.inside.size(); ++c) {
    inside += g.inside[c];
    if (g.inside[c] && queue.empty() && !seen[c]) {
      seen[c] = 1;
      queue.push_back(static_cast<int>(c));
    }
  }
  int reached = 0;
  while (!queue.empty()) {
    const int c = queue.front();
    queue.pop_front();
    ++reached;
    for (int d = 0; d < 4; ++d) {
      const int i = c % g.nu + kDi[d], j = c / g.nu + kDj[d];
      if (i < 0 || j < 0 || i >= g.nu || j >= g.nv) continue;
      const auto n = static_cast<std::size_t>(g.Index(i, j));
      if (g.inside[n] && !seen[n]) {
        seen[n] = 1;
        queue.push_back(static_cast<int>(n));
      }
    }
  }
  return inside > 0 && reached == inside;
}

// Each group of empty cells (4-connected) that reaches the rectangle's edge and that walls close
// off wherever it meets the rest of the room is cut away, unless that splits the room.
void CutClosedCorners(const OutlineInputs& in, Grid& g) {
  const std::vector<char> empty = EmptyCells(in, g);
  std::vector<int> group(empty.size(), -1);
  for (std::size_t start = 0; start < empty.size(); ++start) {
    if (!empty[start] || group[start] >= 0) continue;
    std::vector<int> cells{static_cast<int>(start)};
    group[start] = static_cast<int>(start);
    bool edge = false, closed = true;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      const int i = cells[k] % g.nu, j = cells[k] / g.nu;
      for (int d = 0; d < 4; ++d) {
        const int ni = i + kDi[d], nj = j + kDj[d];
        if (ni < 0 || nj < 0 || ni >= g.nu || nj >= g.nv) {
          edge = true;
          continue;
        }
        const auto n = static_cast<std::size_t>(g.Index(ni, nj));
        if (empty[n]) {
          if (group[n] < 0) {
            group[n] = static_cast<int>(start);
            cells.push_back(static_cast<int>(n));
          }
        } else if (!SideClosed(in, g, i, j, d)) {
          closed = false;
        }
      }
    }
    if (!edge || !closed) continue;
    for (int c : cells) g.inside[static_cast<std::size_t>(c)] = 0;
    if (!InsideConnected(g))
      for (int c : cells) g.inside[static_cast<std::size_t>(c)] = 1;
  }
}

// The wall a side on a line rests on: the bounding wall on a bounding line, else the inner wall
// that overlaps it most.
int WallOfSide(const OutlineInputs& in, const Line& line, int axis, double s0, double s1) {
  if (line.outer) return line.bound;
  int best = -1;
  double overlap = 0;
  for (const auto& w : in.walls) {
    if (w.axis != axis || std::abs(w.offset - line.at) > kOnLine) continue;
    const double o = std::min(w.hi, s1) - std::max(w.lo, s0);
    if (o > overlap) {
      overlap = o;
      best = w.id;
    }
  }
  return best;
}

// The boundary of the inside cells as one counter-clockwise loop of sides; empty when it is not
// one loop (cells touching at a corner only).
std::vector<OutlineSide> TraceBoundary(const OutlineInputs& in, const Grid& g) {
  const int nv1 = g.nv + 1;
  auto vertex = [&](int i, int j) { return i * nv1 + j; };
  std::vector<int> next(static_cast<std::size_t>((g.nu + 1) * nv1), -1);
  int edges = 0;
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) {
      if (!g.inside[static_cast<std::size_t>(g.Index(i, j))]) continue;
      const int corners[4] = {vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1)};
      for (int d = 0; d < 4; ++d) {
        const int ni = i + kDi[d], nj = j + kDj[d];
        if (ni >= 0 && nj >= 0 && ni < g.nu && nj < g.nv && g.inside[static_cast<std::size_t>(g.Index(ni, nj))]) continue;
        int& slot = next[static_cast<std::size_t>(corners[d])];
        if (slot >= 0) return {};
        slot = corners[(d + 1) % 4];
        ++edges;
      }
    }
  int start = -1;
  for (int j = 0; j <= g.nv && start < 0; ++j)
    for (int i = 0; i <= g.nu && start < 0; ++i)
      if (next[static_cast<std::size_t>(vertex(i, j))] >= 0) start = vertex(i, j);
  std::vector<int> loop{start};
  while (loop.size() <= static_cast<std::size_t>(edges)) {
    const int n = next[static_cast<std::size_t>(loop.back())];
    if (n == start) break;
    loop.push_back(n);
  }
  if (loop.size() != static_cast<std::size_t>(edges)) return {};
  // Corners only where the direction turns.
  auto at = [&](int v) {
    return Eigen::Vector2d(g.lines[0][static_cast<std::size_t>(v / nv1)].at, g.lines[1][static_cast<std::size_t>(v % nv1)].at);
  };
  std::vector<int> corners;
  const std::size_t n = loop.size();
  for (std::size_t k = 0; k < n; ++k) {
    const int prev = loop[(k + n - 1) % n], cur = loop[k], nxt = loop[(k + 1) % n];
    const bool straight = (prev / nv1 == cur / nv1 && cur / nv1 == nxt / nv1) || (prev % nv1 == cur % nv1 && cur % nv1 == nxt % nv1);
    if (!straight) corners.push_back(cur);
  }
  std::vector<OutlineSide> sides;
  for (std::size_t k = 0; k < corners.size(); ++k) {
    const int a = corners[k], b = corners[(k + 1) % corners.size()];
    OutlineSide s{at(a), at(b), -1};
    if (a / nv1 == b / nv1) {  // on a u-line
      const double s0 = std::min(s.from.y(), s.to.y()), s1 = std::max(s.from.y(), s.to.y());
      s.wall = WallOfSide(in, g.lines[0][static_cast<std::size_t>(a / nv1)], 0, s0, s1);
    } else {
      const double s0 = std::min(s.from.x(), s.to.x()), s1 = std::max(s.from.x(), s.to.x());
      s.wall = WallOfSide(in, g.lines[1][static_cast<std::size_t>(a % nv1)], 1, s0, s1);
    }
    sides.push_back(s);
  }
  return sides;
}

std::vector<OutlineSide> Rectangle(const OutlineInputs& in) {
  const auto& bound = in.bound;
  const Eigen::Vector2d c00(in.lo[0], in.lo[1]), c10(in.hi[0], in.lo[1]), c11(in.hi[0], in.hi[1]), c01(in.lo[0], in.hi[1]);
  return {{c00, c10, bound[1][0]}, {c10, c11, bound[0][1]}, {c11, c01, bound[1][1]}, {c01, c00, bound[0][0]}};
}

}  // namespace

std::vector<OutlineSide> RectilinearOutline(const OutlineInputs& in) {
  Grid g;
  for (int k = 0; k < 2; ++k) {
    g.lines[static_cast<std::size_t>(k)] = LinesAlong(in, k);
    g.lines[static_cast<std::size_t>(k)].front().bound = in.bound[k][0];
    g.lines[static_cast<std::size_t>(k)].back().bound = in.bound[k][1];
  }
  g.nu = static_cast<int>(g.lines[0].size()) - 1;
  g.nv = static_cast<int>(g.lines[1].size()) - 1;
  if (g.nu < 2 && g.nv < 2) return Rectangle(in);
  CountEvidence(in, g);
  g.inside.assign(g.count.size(), 1);
  CutClosedCorners(in, g);
  if (std::all_of(g.inside.begin(), g.inside.end(), [](char c) { return c != 0; })) return Rectangle(in);
  std::vector<OutlineSide> sides = TraceBoundary(in, g);
  return sides.empty() ? Rectangle(in) : sides;
}

}  // namespace metricsfm::measure_internal
