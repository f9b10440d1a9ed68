// Room measurements: walls are the tall vertical segments; the room's two axes come from their
// normals (a circular mean of four times their angle, so that perpendicular walls agree); along
// each axis the bounding walls are the outermost ones that the floor reaches (a wall seen through
// a doorway lies beyond the floor and is passed over). A side without a wall falls back on the
// floor's extent, which only bounds the room from below.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "doors.hpp"
#include "measure_internal.hpp"
#include "outline.hpp"
#include "walls.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/geometry/plane_analysis.hpp"
#include "metricsfm/measure.hpp"

namespace metricsfm {
namespace {

using measure_internal::Format;
using measure_internal::kZ95;
using measure_internal::Quantile;
using measure_internal::FacesAlong;
using measure_internal::kPi;
using measure_internal::WallFit;
constexpr double kAboveSkirting = 0.3;  // m: vertical points lower may be skirting, sockets, furniture feet

// The kStray-th smallest (or largest) value: the extreme of a cloud's points but for a few strays.
constexpr std::size_t kStray = 20;
double Extreme(std::vector<double> v, bool largest) {
  const std::size_t k = std::min(kStray, v.size() - 1);
  const auto nth = largest ? v.end() - 1 - static_cast<std::ptrdiff_t>(k) : v.begin() + static_cast<std::ptrdiff_t>(k);
  std::nth_element(v.begin(), nth, v.end());
  return *nth;
}

// The room along one axis: its two bounding walls where found, else the floor's extent.
struct Span {
  std::optional<WallFit> low, high;
  double lo = 0, hi = 0;  // offsets along the axis
  bool known = false;
  // How far the floor reaches beyond a bounding wall (past floor_support_m): the model contradicts
  // itself (a drifted reconstruction doubles walls and floors) by that much, and the span's error
  // is at least that.
  double overshoot = 0;
};

// `content_along`: the room's other points (floor, furniture, everything but the walls) along the
// axis; a bounding wall stands within floor_support_m of them. Furniture against a wall hides the
// floor there but supports the wall; a wall seen through a doorway has nothing of the room near it.
Span FindSpan(const Eigen::Vector2d& axis, const std::vector<WallFit>& walls, const std::vector<double>& floor_along,
              const std::vector<double>& content_along, const MeasureOptions& o) {
  std::vector<std::pair<double, const WallFit*>> candidates;
  for (const auto& w : walls)
    if (FacesAlong(w, axis, o)) candidates.emplace_back(axis.dot(w.centre), &w);
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // Extremes that ignore a few stray points: the floor near a wall is often hidden behind furniture,
  // so a percentile of the points would end well short of the wall.
  const bool content = content_along.size() >= 2 * kStray, floor = floor_along.size() >= 2 * kStray;
  const double c_lo = content ? Extreme(content_along, false) : 0, c_hi = content ? Extreme(content_along, true) : 0;
  Span s;
  for (const auto& [off, w] : candidates)
    if (!content || off >= c_lo - o.floor_support_m) {
      s.low = *w;
      s.lo = off;
      break;
    }
  for (auto it = candidates.rbegin(); it != candidates.rend(); ++it) {
    if (s.low && it->first < s.lo + 2 * o.min_wall_length_m) break;  // the same wall, or its near twin
    if (!content || it->first <= c_hi + o.floor_support_m) {
      s.high = *it->second;
      s.hi = it->first;
      break;
    }
  }
  if (s.low && !s.high && floor && s.lo > Quantile(floor_along, 0.5)) {  // the one wall found bounds the high side
    s.high = s.low;
    s.hi = s.lo;
    s.low.reset();
  }
  if (floor) {
    const double f_lo = Extreme(floor_along, false), f_hi = Extreme(floor_along, true);
    if (s.low) s.overshoot = std::max(s.overshoot, s.lo - f_lo - o.floor_support_m);
    if (s.high) s.overshoot = std::max(s.overshoot, f_hi - s.hi - o.floor_support_m);
  }
  if (!s.low) s.lo = floor ? Extreme(floor_along, false) : 0;
  if (!s.high) s.hi = floor ? Extreme(floor_along, true) : 0;
  s.known = (s.low || floor) && (s.high || floor) && s.hi > s.lo;
  return s;
}

Measurement SpanMeasurement(const Span& s, double rel_sigma, const char* axis_name) {
  Measurement m;
  if (!s.known) {
    m.basis = std::string("unknown: neither bounding walls nor floor along the ") + axis_name;
    return m;
  }
  m.value = s.hi - s.lo;
  const double geo = std::sqrt(std::pow(s.low ? s.low->rms : 0, 2) + std::pow(s.high ? s.high->rms : 0, 2) +
                               s.overshoot * s.overshoot);
  const double sigma = std::hypot(m.value * rel_sigma, geo);
  m.lo95 = m.value - kZ95 * sigma;
  if (s.low && s.high) {
    m.hi95 = m.value + kZ95 * sigma;
    m.basis = "between two walls (segments " + std::to_string(s.low->segment) + " and " + std::to_string(s.high->segment) + ")";
    if (s.overshoot > 0) m.basis += Format("; the floor reaches %.2f m past a wall, which widens the interval", s.overshoot + 0);
  } else {
    m.basis = std::string("at least: the floor's extent, ") + (s.low || s.high ? "a bounding wall" : "both bounding walls") +
              " not seen";
  }
  return m;
}

}  // namespace

namespace {

Measurement CeilingHeight(const std::vector<double>& ceiling_z, const std::vector<double>& floor_z, double rel_sigma) {
  Measurement m;
  if (ceiling_z.size() < 20) {
    m.basis = "unknown: the ceiling was not seen (no ceiling segment)";
    return m;
  }
  m.value = Quantile(ceiling_z, 0.5);
  auto rms = [](const std::vector<double>& v, double centre) {
    double ss = 0;
    for (double z : v) ss += (z - centre) * (z - centre);
    return v.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(v.size()));
  };
  const double sigma = std::hypot(m.value * rel_sigma, std::hypot(rms(ceiling_z, m.value), rms(floor_z, 0.0)));
  m.lo95 = m.value - kZ95 * sigma;
  m.hi95 = m.value + kZ95 * sigma;
  m.basis = "ceiling plane above the floor (" + std::to_string(ceiling_z.size()) + " points)";
  return m;
}

// The area within the outline when walls bound every side. Each side's wall moves the area by its
// length times the wall's own spread; a span whose floor overshoots its walls by that over the other span.
Measurement FloorArea(const RoomMeasurements& r, const Span& a, const Span& b, const std::vector<Eigen::Vector2d>& floor_xy,
                      double rel_sigma, double tolerance_deg) {
  Measurement m;
  if (r.outline_complete) {
    double var = 0;
    for (const auto& w : r.walls) var += std::pow(w.length * w.rms, 2);
    const double la = a.hi - a.lo, lb = b.hi - b.lo;
    var += std::pow(lb * a.overshoot, 2) + std::pow(la * b.overshoot, 2);
    m.value = std::abs(geometry::PolygonArea(r.outline));
    const double rel = std::sqrt(std::pow(2 * rel_sigma, 2) + var / (m.value * m.value));
    m.lo95 = m.value * (1 - kZ95 * rel);
    m.hi95 = m.value * (1 + kZ95 * rel);
    const double theta = r.axis_deg * kPi / 180;
    const auto oblique = std::count_if(r.walls.begin(), r.walls.end(), [&](const WallMeasure& w) {
      return std::abs(std::remainder(std::atan2(w.normal.y(), w.normal.x()) - theta, kPi / 2)) > tolerance_deg * kPi / 180;
    });
    m.basis = r.outline.size() == 4 && oblique == 0
                  ? "the rectangle of the four bounding walls"
                  : "the outline of its " + std::to_string(r.outline.size()) + " walls (corners of the bounding rectangle closed off by walls" +
                        (oblique > 0 ? ", " + std::to_string(oblique) + " of them at an angle to the room's axes)" : ")");
  } else if (floor_xy.size() >= 20) {
    m.value = geometry::ConvexHullArea(floor_xy);
    m.lo95 = m.value * (1 - kZ95 * 2 * rel_sigma);
    m.basis = "at least: the convex hull of the floor seen (walls missing)";
  } else {
    m.basis = "unknown: no floor and no bounding walls";
  }
  return m;
}

// A side's wall: its inward normal and offset, the side's length, and how much of it the wall shows.
WallMeasure SideWall(const WallFit& fit, const Eigen::Vector2d& inward, double offset, double side, const MeasureOptions& o) {
  WallMeasure w;
  w.segment = fit.segment;
  w.normal = inward;
  w.offset = offset;
  w.seen_length = fit.t_hi - fit.t_lo;
  w.length = side > 0 ? side : w.seen_length;
  w.seen_fraction = std::min(1.0, w.seen_length / w.length);
  w.rms = fit.rms;
  w.seen = w.seen_fraction >= o.full_view_fraction;
  return w;
}

// The outline inputs in the room's (u, v) frame: the bounding rectangle, the walls along the axes
// with their extents, and the points that show where the room is.
measure_internal::OutlineInputs OutlineFrame(const Span& sa, const Span& sb, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                             const std::vector<WallFit>& walls, const std::vector<Eigen::Vector2d>& evidence,
                                             const std::vector<Eigen::Vector2d>& vertical, const MeasureOptions& o) {
  measure_internal::OutlineInputs in;
  in.lo[0] = sa.lo, in.hi[0] = sa.hi, in.lo[1] = sb.lo, in.hi[1] = sb.hi;
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const WallFit& w = walls[k];
    const int axis = FacesAlong(w, a, o) ? 0 : FacesAlong(w, b, o) ? 1 : -1;
    if (axis < 0) {
      const Eigen::Vector2d e0 = w.centre + w.t_lo * w.tangent, e1 = w.centre + w.t_hi * w.tangent;
      in.oblique.push_back({{a.dot(e0), b.dot(e0)}, {a.dot(e1), b.dot(e1)}, static_cast<int>(k)});
      continue;
    }
    const Eigen::Vector2d& across = axis == 0 ? a : b;
    const Eigen::Vector2d& along = axis == 0 ? b : a;
    const double e0 = along.dot(w.centre + w.t_lo * w.tangent), e1 = along.dot(w.centre + w.t_hi * w.tangent);
    in.walls.push_back({axis, across.dot(w.centre), std::min(e0, e1), std::max(e0, e1), static_cast<int>(k)});
    const Span& s = axis == 0 ? sa : sb;
    if (s.low && s.low->segment == w.segment) in.bound[axis][0] = static_cast<int>(k);
    if (s.high && s.high->segment == w.segment) in.bound[axis][1] = static_cast<int>(k);
  }
  for (const auto& p : evidence) in.evidence.emplace_back(a.dot(p), b.dot(p));
  for (const auto& p : vertical) in.vertical.emplace_back(a.dot(p), b.dot(p));
  return in;
}

// The outline's corners and the walls along its sides, counter-clockwise. With both spans known
// the outline is the bounding rectangle less the corners that walls close off.
void Outline(const Span& sa, const Span& sb, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::vector<WallFit>& walls,
             const std::vector<Eigen::Vector2d>& evidence, const std::vector<Eigen::Vector2d>& vertical, const MeasureOptions& o,
             RoomMeasurements& r) {
  if (sa.known && sb.known) {
    const measure_internal::OutlineInputs frame = OutlineFrame(sa, sb, a, b, walls, evidence, vertical, o);
    auto sides = measure_internal::RectilinearOutline(frame);
    measure_internal::CutObliqueWalls(frame, sides);
    r.outline_complete = true;
    for (const auto& s : sides) {
      const Eigen::Vector2d from = s.from.x() * a + s.from.y() * b, to = s.to.x() * a + s.to.y() * b;
      const Eigen::Vector2d d = (s.to - s.from).normalized();
      const Eigen::Vector2d inward = -d.y() * a + d.x() * b;  // left of the counter-clockwise side
      r.outline.push_back(from);
      r.outline_complete = r.outline_complete && s.wall >= 0;
      if (s.wall < 0) continue;
      WallMeasure w = SideWall(walls[static_cast<std::size_t>(s.wall)], inward, inward.dot(from), (to - from).norm(), o);
      w.from = from;
      w.to = to;
      r.walls.push_back(w);
    }
    return;
  }
  // A side's length is the other axis's span; unknown, the wall counts as seen over what it shows.
  const double side_a = sb.known ? sb.hi - sb.lo : 0, side_b = sa.known ? sa.hi - sa.lo : 0;
  const struct {
    const std::optional<WallFit>& fit;
    Eigen::Vector2d inward;
    double offset, side;
  } sides[] = {{sb.low, b, sb.lo, side_b}, {sa.high, -a, -sa.hi, side_a}, {sb.high, -b, -sb.hi, side_b},
               {sa.low, a, sa.lo, side_a}};
  for (const auto& s : sides)
    if (s.fit) r.walls.push_back(SideWall(*s.fit, s.inward, s.offset, s.side, o));
}

// "seen over 92 % and 85 % of their length", or which corner is extrapolated.
void AddWallViews(const RoomMeasurements& r, const Span& s, Measurement& m) {
  if (!s.low || !s.high) return;
  std::vector<double> fractions;
  auto is = [](const WallMeasure& w, const WallFit& f) {  // a segment split at a crease has faces of other directions
    return w.segment == f.segment && std::abs(w.normal.dot(f.normal)) > 0.9;
  };
  for (const auto& w : r.walls)
    if (is(w, *s.low) || is(w, *s.high)) fractions.push_back(w.seen_fraction * 100);
  if (fractions.size() != 2) return;
  const bool both = fractions[0] >= 80 && fractions[1] >= 80;
  m.basis += Format(both ? ", seen over %.0f %% and %.0f %% of their length" :
                           ", seen over %.0f %% and %.0f %% of their length: a corner is extrapolated",
                    fractions[0], fractions[1]);
}

}  // namespace

RoomMeasurements MeasureRoom(const RoomInputs& in, const MeasureOptions& o) {
  o.Check();
  if (in.labels.size() != in.points.size())
    ThrowBadInput("room inputs", "", std::to_string(in.labels.size()) + " labels for " + std::to_string(in.points.size()) + " points");
  std::vector<std::vector<Eigen::Vector3d>> by_segment(in.segments.size());
  std::vector<Eigen::Vector2d> floor_xy, content_xy, ceiling_xy, vertical_xy;
  std::vector<double> floor_z, ceiling_z;
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    const int l = in.labels[i];
    if (l < 0 || static_cast<std::size_t>(l) >= in.segments.size()) continue;
    const Eigen::Vector3d p = in.points[i].cast<double>();
    const PlaneSegment& seg = in.segments[static_cast<std::size_t>(l)];
    if (seg.is_floor) {
      floor_xy.push_back(p.head<2>());
      floor_z.push_back(p.z());
    } else if (seg.is_ceiling) {
      ceiling_z.push_back(p.z());
      ceiling_xy.push_back(p.head<2>());
    } else if (seg.kind == SegmentClass::kVertical) {
      by_segment[static_cast<std::size_t>(l)].push_back(p);
      if (p.z() > kAboveSkirting) vertical_xy.push_back(p.head<2>());
    } else {
      content_xy.push_back(p.head<2>());
    }
  }
  // Walls bound the room; shorter ones may still close off a corner of it (outline.cpp).
  std::vector<WallFit> walls, short_walls;
  for (std::size_t s = 0; s < by_segment.size(); ++s)
    for (const auto& face : measure_internal::SplitAtCreases(by_segment[s], o.manhattan_tolerance_deg)) {
      auto w = measure_internal::FitWall(face, static_cast<int>(s), o, o.min_corner_wall_length_m);
      if (w && w->t_hi - w->t_lo >= o.min_wall_length_m) {
        walls.push_back(*w);
        continue;
      }
      if (w) short_walls.push_back(*w);
      for (const auto& p : face) content_xy.push_back(p.head<2>());  // furniture, as far as the spans go
    }
  content_xy.insert(content_xy.end(), floor_xy.begin(), floor_xy.end());

  RoomMeasurements r;
  const double theta = walls.empty() ? 0.0 : measure_internal::AxisAngle(walls, o.manhattan_tolerance_deg);
  r.axis_deg = theta * 180 / kPi;
  const Eigen::Vector2d a(std::cos(theta), std::sin(theta)), b(-std::sin(theta), std::cos(theta));
  std::vector<double> floor_a, floor_b, content_a, content_b;
  for (const auto& p : floor_xy) {
    floor_a.push_back(a.dot(p));
    floor_b.push_back(b.dot(p));
  }
  for (const auto& p : content_xy) {
    content_a.push_back(a.dot(p));
    content_b.push_back(b.dot(p));
  }
  const Span sa = FindSpan(a, walls, floor_a, content_a, o), sb = FindSpan(b, walls, floor_b, content_b, o);
  Measurement ma = SpanMeasurement(sa, in.scale_rel_sigma, "first axis");
  Measurement mb = SpanMeasurement(sb, in.scale_rel_sigma, "second axis");
  std::vector<Eigen::Vector2d> evidence = content_xy;  // where the room is: all but the walls
  evidence.insert(evidence.end(), ceiling_xy.begin(), ceiling_xy.end());
  std::vector<WallFit> outline_walls = walls;
  outline_walls.insert(outline_walls.end(), short_walls.begin(), short_walls.end());
  Outline(sa, sb, a, b, outline_walls, evidence, vertical_xy, o, r);
  AddWallViews(r, sa, ma);
  AddWallViews(r, sb, mb);
  const bool a_shorter = !mb.known() || (ma.known() && ma.value <= mb.value);
  r.width = a_shorter ? ma : mb;
  r.length = a_shorter ? mb : ma;
  r.ceiling_height = CeilingHeight(ceiling_z, floor_z, in.scale_rel_sigma);
  r.floor_area = FloorArea(r, sa, sb, floor_xy, in.scale_rel_sigma, o.manhattan_tolerance_deg);
  r.doors = measure_internal::FindDoors(in, r.walls, o);
  if (walls.empty())
    r.warnings.push_back("no walls found (vertical segments reaching " +
                         Format("%.1f m, spanning %.1f m of height and %.1f m along the floor", o.min_wall_top_m,
                                o.min_wall_height_m, o.min_wall_length_m) + ")");
  if (std::max(sa.overshoot, sb.overshoot) > 0)
    r.warnings.push_back(Format("the floor reaches %.2f m past a bounding wall: the model contradicts itself (a drifted "
                                "reconstruction?), and the intervals are widened by that much",
                                std::max(sa.overshoot, sb.overshoot)));
  if (!r.outline_complete && !r.outline.empty())
    r.warnings.push_back("the outline is the part seen: not every side of the room has a wall");
  return r;
}

}  // namespace metricsfm
