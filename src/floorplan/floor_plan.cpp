// The floor plan's geometry: sides classed by the wall they rest on, wall lengths, dimension
// lines for the room's two principal spans outside the outline.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drawing.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/geometry/plane_analysis.hpp"

namespace metricsfm {
namespace {

constexpr double kOnWall = 0.05;       // metres: a side whose ends are this close to a wall's plane lies on it
constexpr double kDimensionGap = 0.5;  // metres between the outline and a dimension line

// The wall whose plane holds both ends of a side, or nullptr.
const WallMeasure* WallOf(const RoomMeasurements& room, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  for (const auto& w : room.walls)
    if (std::fabs(w.normal.dot(a) - w.offset) < kOnWall && std::fabs(w.normal.dot(b) - w.offset) < kOnWall) return &w;
  return nullptr;
}

std::string Metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m", v);
  return buf;
}

void Extend(FloorPlan& plan, const Eigen::Vector2d& p) {
  plan.min = plan.min.cwiseMin(p);
  plan.max = plan.max.cwiseMax(p);
}

// A dimension line for a span along `axis` (unit), placed beyond the outline on the side of -normal.
void AddSpan(FloorPlan& plan, const std::vector<Eigen::Vector2d>& outline, const Eigen::Vector2d& axis,
             const Eigen::Vector2d& normal, const Measurement& m) {
  if (!m.known()) return;
  double lo = INFINITY, hi = -INFINITY, below = INFINITY;
  for (const auto& p : outline) {
    lo = std::min(lo, axis.dot(p));
    hi = std::max(hi, axis.dot(p));
    below = std::min(below, normal.dot(p));
  }
  PlanDimension d;
  d.a = lo * axis + below * normal;
  d.b = hi * axis + below * normal;
  d.line_a = d.a - kDimensionGap * normal;
  d.line_b = d.b - kDimensionGap * normal;
  d.label = PlanLabel(m);
  plan.dimensions.push_back(d);
  Extend(plan, d.line_a - 0.3 * normal);
  Extend(plan, d.line_b - 0.3 * normal);
}

// Where along the side from a to b its length label goes: the middle of the longest stretch that
// no door on its wall (with its swing, a leaf's width to either side of its centre) covers.
double LabelPlace(const RoomMeasurements& room, const WallMeasure& wall, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double length = (b - a).norm();
  const Eigen::Vector2d along = (b - a) / length;
  std::vector<std::pair<double, double>> doors;
  for (const DoorMeasure& d : room.doors)
    if (d.wall_segment == wall.segment && d.width.known()) {
      const double t = along.dot(d.centre - a);
      doors.emplace_back(t - d.width.value, t + d.width.value);
    }
  std::sort(doors.begin(), doors.end());
  double best_from = 0, best_to = 0, from = 0;
  for (const auto& [lo, hi] : doors) {
    if (lo - from > best_to - best_from) best_from = from, best_to = lo;
    from = std::max(from, hi);
  }
  if (length - from > best_to - best_from) best_from = from, best_to = length;
  return best_to > best_from ? (best_from + best_to) / 2 : length / 2;
}

}  // namespace

namespace floorplan {

double ReadableAngleDeg(const Eigen::Vector2d& along) {
  double angle = std::atan2(along.y(), along.x()) * 180 / M_PI;
  if (angle > 90) angle -= 180;
  if (angle <= -90) angle += 180;
  return angle;
}

DimensionDrawing DrawDimension(const PlanDimension& d) {
  const Eigen::Vector2d along = (d.b - d.a).normalized(), across = (d.line_a - d.a).normalized();
  const Eigen::Vector2d tick = 0.07 * (along + across);
  DimensionDrawing out;
  out.lines = {{{d.a + 0.05 * across, d.line_a + 0.1 * across},
                {d.b + 0.05 * across, d.line_b + 0.1 * across},
                {d.line_a, d.line_b},
                {d.line_a - tick, d.line_a + tick},
                {d.line_b - tick, d.line_b + tick}}};
  out.label_at = (d.line_a + d.line_b) / 2 + 0.15 * across;
  out.label_angle_deg = ReadableAngleDeg(along);
  return out;
}

}  // namespace floorplan

namespace {

// The opening across the wall, the leaf standing open at right angles from one jamb, its swing,
// and "door 0.92 m +- 0.05" inside the room.
void AddDoor(FloorPlan& plan, const RoomMeasurements& room, const DoorMeasure& d) {
  const WallMeasure* wall = nullptr;
  for (const auto& w : room.walls)
    if (w.segment == d.wall_segment) wall = &w;
  if (!wall || !d.width.known()) return;
  const Eigen::Vector2d n = wall->normal, u(-n.y(), n.x());
  const double r = d.width.value;
  const Eigen::Vector2d hinge = d.centre - 0.5 * r * u, latch = d.centre + 0.5 * r * u;
  plan.lines.push_back({hinge, latch, PlanLayer::kDoorOpening});
  plan.lines.push_back({hinge, hinge + r * n, PlanLayer::kDoor});
  constexpr int kArcSteps = 12;
  for (int k = 0; k < kArcSteps; ++k) {
    auto at = [&](int i) {
      const double a = 0.5 * M_PI * i / kArcSteps;
      return Eigen::Vector2d(hinge + r * (std::sin(a) * n + std::cos(a) * u));
    };
    plan.lines.push_back({at(k), at(k + 1), PlanLayer::kDoor});
  }
  plan.texts.push_back({d.centre + (r + 0.2) * n, 0.1, floorplan::ReadableAngleDeg(u), "door " + PlanLabel(d.width)});
}

}  // namespace

const char* PlanLayerName(PlanLayer layer) {
  switch (layer) {
    case PlanLayer::kWallSeen: return "WALLS";
    case PlanLayer::kWallExtrapolated: return "WALLS_EXTRAPOLATED";
    case PlanLayer::kOpenSide: return "OPEN_SIDES";
    case PlanLayer::kDimension: return "DIMENSIONS";
    case PlanLayer::kText: return "TEXT";
    case PlanLayer::kDoorOpening: return "DOOR_OPENINGS";
    case PlanLayer::kDoor: return "DOORS";
  }
  return "0";
}

std::string PlanLabel(const Measurement& m, const char* unit) {
  if (!m.known()) return "";
  char buf[64];
  if (!std::isfinite(m.hi95))
    std::snprintf(buf, sizeof buf, "at least %.2f %s", m.value, unit);
  else
    std::snprintf(buf, sizeof buf, "%.2f %s +- %.2f", m.value, unit, (m.hi95 - m.lo95) / 2);
  return buf;
}

FloorPlan BuildFloorPlan(const RoomMeasurements& room) {
  if (room.outline.size() < 3) throw Error(ErrorKind::kBadInput, "floor plan: the room has no outline (no floor or walls measured)");
  FloorPlan plan;
  plan.min = plan.max = room.outline.front();
  const std::size_t n = room.outline.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = room.outline[i], b = room.outline[(i + 1) % n];
    const WallMeasure* wall = WallOf(room, a, b);
    const PlanLayer layer = !wall ? PlanLayer::kOpenSide : wall->seen ? PlanLayer::kWallSeen : PlanLayer::kWallExtrapolated;
    plan.lines.push_back({a, b, layer});
    Extend(plan, a);
    if (wall) {  // its length inside the room, along the side, clear of its doors' swings
      const Eigen::Vector2d along = (b - a).normalized();
      plan.texts.push_back({a + LabelPlace(room, *wall, a, b) * along + 0.25 * wall->normal, 0.12,
                            floorplan::ReadableAngleDeg(along), Metres((b - a).norm()) + (wall->seen ? "" : " (extrapolated)")});
    }
  }
  for (const DoorMeasure& d : room.doors) AddDoor(plan, room, d);
  const double t = room.axis_deg * M_PI / 180;
  const Eigen::Vector2d u(std::cos(t), std::sin(t)), v(-std::sin(t), std::cos(t));
  // Which axis is the length: the outline's longer extent.
  double u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
  for (const auto& p : room.outline) {
    u_lo = std::min(u_lo, u.dot(p));
    u_hi = std::max(u_hi, u.dot(p));
    v_lo = std::min(v_lo, v.dot(p));
    v_hi = std::max(v_hi, v.dot(p));
  }
  const bool u_long = u_hi - u_lo >= v_hi - v_lo;
  AddSpan(plan, room.outline, u, v, u_long ? room.length : room.width);
  AddSpan(plan, room.outline, v, -u, u_long ? room.width : room.length);
  // The labels at the floor's centroid (inside an L, where the corners' mean may not be), one
  // above another on the page (its y is the model's y).
  const Eigen::Vector2d centre = geometry::PolygonCentroid(room.outline), line(0, 0.3);
  if (room.floor_area.known())
    plan.texts.push_back({centre, 0.16, 0, "floor " + PlanLabel(room.floor_area, "m2")});
  if (room.ceiling_height.known())
    plan.texts.push_back({centre - line, 0.12, 0, "ceiling " + PlanLabel(room.ceiling_height)});
  if (!room.outline_complete)
    plan.texts.push_back({centre + line, 0.12, 0, "part seen: the room goes on past the dotted sides"});
  return plan;
}

}  // namespace metricsfm
