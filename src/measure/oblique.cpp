// Walls at an angle to both of the room's axes (a corner cut off by a chimney breast or a bay, a
// wall that is not square to the others): each cuts the outline along its line where it closes
// off a part of the outline that nothing of the room fills, the same two tests the rectilinear
// corners pass (outline.cpp), on a polygon instead of a grid.
#include <algorithm>
#include <cmath>

#include "metricsfm/geometry/plane_analysis.hpp"
#include "outline.hpp"

namespace metricsfm::measure_internal {
namespace {

constexpr double kMinDepth = 0.2;     // m: a cut reaching less far behind the line is a wall's tilt, not a corner
constexpr double kShrink = 0.15;      // m: evidence this close to the cut's sides is walls' spill
constexpr double kEmptyShare = 0.05;  // a cut region holding under this share of the room's density is empty
constexpr double kClosed = 0.7;       // share of the cut's length that the wall or vertical points must close
constexpr double kStep = 0.1;         // m: the cut's closure is read in steps this long ...
constexpr double kOnLine = 0.1;       // ... from vertical points this close to the line ...
constexpr int kMinVertical = 3;       // ... this many to a step
constexpr double kCornerGap = 0.2;    // m: a wall's segment stops this short of the corners it meets
constexpr double kSliver = 1.0;       // m: a side without a wall that a cut leaves shorter than this, between
                                      // two walls whose lines meet this near it, is dropped

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool Inside(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (std::size_t k = 0, j = poly.size() - 1; k < poly.size(); j = k++) {
    const Eigen::Vector2d &a = poly[k], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y())) in = !in;
  }
  return in;
}

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t = std::clamp(d.dot(p - a) / std::max(d.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * d - p).norm();
}

// A cut of the outline along a line: sides [first, last] (cyclic) lie wholly or partly behind it;
// `enter` on side `first`, `leave` on side `last`.
struct Cut {
  std::size_t first = 0, last = 0;
  Eigen::Vector2d enter, leave;
  std::vector<Eigen::Vector2d> region;  // what it removes, counter-clockwise
};

// The cut along the line through `at` with unit normal `n` (the room on its positive side), when
// the outline's corners behind it form one run.
bool FindCut(const std::vector<OutlineSide>& sides, const Eigen::Vector2d& at, const Eigen::Vector2d& n, Cut& cut) {
  const std::size_t m = sides.size();
  std::vector<double> d(m);
  for (std::size_t k = 0; k < m; ++k) d[k] = n.dot(sides[k].from - at);
  std::size_t starts = 0, start = 0;
  for (std::size_t k = 0; k < m; ++k)
    if (d[k] < 0 && d[(k + m - 1) % m] >= 0) {
      ++starts;
      start = k;
    }
  if (starts != 1) return false;
  std::size_t end = start;
  while (d[(end + 1) % m] < 0) end = (end + 1) % m;
  cut.first = (start + m - 1) % m;  // the side from the last corner in front into the first behind
  cut.last = end;                    // the side from the last corner behind out again
  auto cross = [&](std::size_t side) {
    const Eigen::Vector2d &a = sides[side].from, &b = sides[side].to;
    const double da = n.dot(a - at), db = n.dot(b - at);
    return Eigen::Vector2d(a + (b - a) * (da / (da - db)));
  };
  cut.enter = cross(cut.first);
  cut.leave = cross(cut.last);
  cut.region = {cut.leave, cut.enter};
  for (std::size_t k = start;; k = (k + 1) % m) {  // counter-clockwise, as the outline runs
    cut.region.push_back(sides[k].from);
    if (k == end) break;
  }
  return true;
}

// The share of the cut's length that the wall's extent or vertical points on its line close.
double CutClosure(const OutlineInputs& in, const ObliqueWall& w, const Cut& cut, const Eigen::Vector2d& n) {
  const Eigen::Vector2d t = (cut.leave - cut.enter).normalized();
  const double length = (cut.leave - cut.enter).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length / kStep)));
  const double step = length / steps;
  std::vector<int> points(static_cast<std::size_t>(steps), 0);
  const double w0 = t.dot(w.from - cut.enter), w1 = t.dot(w.to - cut.enter);
  for (int k = 0; k < steps; ++k) {
    const double centre = (k + 0.5) * step;
    if (centre >= std::min(w0, w1) - kCornerGap && centre <= std::max(w0, w1) + kCornerGap)
      points[static_cast<std::size_t>(k)] = kMinVertical;
  }
  for (const auto& p : in.vertical) {
    const double along = t.dot(p - cut.enter);
    if (std::abs(n.dot(p - cut.enter)) > kOnLine || along < 0 || along >= length) continue;
    ++points[static_cast<std::size_t>(std::min(steps - 1, static_cast<int>(along / step)))];
  }
  const auto closed = std::count_if(points.begin(), points.end(), [](int c) { return c >= kMinVertical; });
  return static_cast<double>(closed) / steps;
}

// Whether the region holds under kEmptyShare of the room's mean evidence density, away from its sides.
bool RegionEmpty(const OutlineInputs& in, const std::vector<Eigen::Vector2d>& room, const Cut& cut) {
  const double room_area = std::abs(geometry::PolygonArea(room)), area = std::abs(geometry::PolygonArea(cut.region));
  std::size_t total = 0, inside = 0;
  double perimeter = 0;
  for (std::size_t k = 0; k < cut.region.size(); ++k) perimeter += (cut.region[(k + 1) % cut.region.size()] - cut.region[k]).norm();
  for (const auto& p : in.evidence) {
    if (!Inside(room, p)) continue;
    ++total;
    if (!Inside(cut.region, p)) continue;
    double edge = 1e9;
    for (std::size_t k = 0; k < cut.region.size(); ++k)
      edge = std::min(edge, SegmentDistance(p, cut.region[k], cut.region[(k + 1) % cut.region.size()]));
    inside += edge > kShrink;
  }
  const double shrunk = std::max(0.25 * area, area - perimeter * kShrink);
  const double density = room_area > 0 ? static_cast<double>(total) / room_area : 0;
  return static_cast<double>(inside) < kEmptyShare * density * shrunk;
}

// Replaces the sides a cut removes with the one along its line, resting on wall `id`.
void ApplyCut(std::vector<OutlineSide>& sides, const Cut& cut, int id) {
  const std::size_t m = sides.size();
  std::vector<OutlineSide> out;
  const OutlineSide first = sides[cut.first], last = sides[cut.last];
  for (std::size_t k = (cut.last + 1) % m; k != cut.first; k = (k + 1) % m) out.push_back(sides[k]);
  out.push_back({first.from, cut.enter, first.wall});
  out.push_back({cut.enter, cut.leave, id});
  out.push_back({cut.leave, last.to, last.wall});
  sides = out;
}

// A side without a wall (the floor's extent) that a cut left shorter than kSliver between two walls:
// the walls meet where their lines cross, when that is near it (an acute corner the floor thins into).
void DropSlivers(std::vector<OutlineSide>& sides) {
  for (std::size_t k = 0; k < sides.size() && sides.size() > 3; ++k) {
    const OutlineSide& s = sides[k];
    const std::size_t m = sides.size(), p = (k + m - 1) % m, q = (k + 1) % m;
    if (s.wall >= 0 || sides[p].wall < 0 || sides[q].wall < 0 || (s.to - s.from).norm() >= kSliver) continue;
    const Eigen::Vector2d dp = sides[p].to - sides[p].from, dq = sides[q].to - sides[q].from;
    const double den = Cross(dp, dq);
    if (std::abs(den) < 1e-9 * dp.norm() * dq.norm()) continue;
    const Eigen::Vector2d x = sides[p].from + dp * (Cross(sides[q].from - sides[p].from, dq) / den);
    if ((x - 0.5 * (s.from + s.to)).norm() > kSliver) continue;
    sides[p].to = x;
    sides[q].from = x;
    sides.erase(sides.begin() + static_cast<std::ptrdiff_t>(k));
    k = 0;
  }
}

}  // namespace

void CutObliqueWalls(const OutlineInputs& in, std::vector<OutlineSide>& sides) {
  std::vector<const ObliqueWall*> order;
  for (const auto& w : in.oblique) order.push_back(&w);
  std::sort(order.begin(), order.end(), [](const ObliqueWall* a, const ObliqueWall* b) {
    return (a->to - a->from).squaredNorm() > (b->to - b->from).squaredNorm();
  });
  for (const ObliqueWall* w : order) {
    if (sides.size() < 3) return;
    std::vector<Eigen::Vector2d> room;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const auto& s : sides) room.push_back(s.from);
    for (const auto& p : room) centroid += p / static_cast<double>(room.size());
    const Eigen::Vector2d t = (w->to - w->from).normalized(), mid = 0.5 * (w->from + w->to);
    Eigen::Vector2d n(-t.y(), t.x());
    if (n.dot(centroid - mid) < 0) n = -n;
    Cut cut;
    if (!FindCut(sides, mid, n, cut)) continue;
    double depth = 0;
    for (const auto& p : cut.region) depth = std::max(depth, -n.dot(p - mid));
    if (depth < kMinDepth || CutClosure(in, *w, cut, n) < kClosed || !RegionEmpty(in, room, cut)) continue;
    ApplyCut(sides, cut, w->id);
    DropSlivers(sides);
  }
}

}  // namespace metricsfm::measure_internal
