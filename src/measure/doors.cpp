// Doors in the bounding walls, read from the points near each wall's plane. Nothing here knows
// what a door looks like beyond what every door shares: it stands on the floor, it is a door's
// width, it rises above the furniture, and where it is the wall's own plane is missing (a leaf
// proud of it or set back in a reveal, an opening that shows what lies behind), with the plane on
// either side.
#include "doors.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "measure_internal.hpp"

namespace metricsfm::measure_internal {
namespace {

constexpr double kColumn = 0.05;  // m along the wall: the width's resolution
constexpr double kRow = 0.20;     // m of height per cell: enough points per cell on a sparse wall
constexpr double kBand0 = 0.15;   // the door's evidence is read from here (above skirting clutter) ...
constexpr double kReach = 0.6;    // points up to this far from the plane (either side) are read
constexpr int kMinPoints = 3;     // a cell with fewer is empty
constexpr double kSideMargin = 0.1;  // m past the ends of the wall's side of the outline still read

enum class Cell { kEmpty, kPlane, kOff, kHidden };

struct WallPoint {
  double t, z, d;  // along the wall, height, distance from the plane into the room
};

struct WallGrid {
  double t0 = 0, top = 0;  // the wall's first column's start, the height its plane was seen to
  int cols = 0, rows = 0;
  std::vector<Cell> cells;  // row-major: cells[r * cols + c]
  std::vector<double> medians;
  Cell at(int c, int r) const { return cells[static_cast<std::size_t>(r * cols + c)]; }
};

std::vector<WallPoint> PointsNear(const RoomInputs& in, const WallMeasure& w) {
  const Eigen::Vector2d u(-w.normal.y(), w.normal.x());
  // Along its side of the outline only: an inner wall's plane runs on through the room past its end.
  double t_lo = -INFINITY, t_hi = INFINITY;
  if (w.from != w.to) {
    t_lo = std::min(u.dot(w.from), u.dot(w.to)) - kSideMargin;
    t_hi = std::max(u.dot(w.from), u.dot(w.to)) + kSideMargin;
  }
  std::vector<WallPoint> out;
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    const int l = in.labels[i];
    if (l >= 0 && static_cast<std::size_t>(l) < in.segments.size() &&
        (in.segments[static_cast<std::size_t>(l)].is_floor || in.segments[static_cast<std::size_t>(l)].is_ceiling))
      continue;
    const Eigen::Vector2d xy = in.points[i].head<2>().cast<double>();
    const double d = w.normal.dot(xy) - w.offset;
    const double t = u.dot(xy);
    if (std::abs(d) <= kReach && in.points[i].z() > 0.02 && t >= t_lo && t <= t_hi) out.push_back({t, in.points[i].z(), d});
  }
  return out;
}

// The grid of one wall; rows = 0 when its plane was not seen over door_min_top_m of height.
WallGrid BuildGrid(const std::vector<WallPoint>& pts, const MeasureOptions& o) {
  WallGrid g;
  std::vector<double> t, z;
  for (const auto& p : pts)
    if (std::abs(p.d) <= o.door_plane_tolerance_m) {
      t.push_back(p.t);
      z.push_back(p.z);
    }
  if (t.size() < 100) return g;
  g.t0 = Quantile(t, 0.01);
  g.top = Quantile(z, 0.98);
  if (g.top < o.door_min_top_m) return g;
  g.cols = static_cast<int>(std::ceil((Quantile(t, 0.99) - g.t0) / kColumn));
  g.rows = static_cast<int>(std::ceil(g.top / kRow));
  std::vector<std::vector<double>> ds(static_cast<std::size_t>(g.cols * g.rows));
  for (const auto& p : pts) {
    const int c = static_cast<int>(std::floor((p.t - g.t0) / kColumn)), r = static_cast<int>(std::floor(p.z / kRow));
    if (c >= 0 && c < g.cols && r >= 0 && r < g.rows) ds[static_cast<std::size_t>(r * g.cols + c)].push_back(p.d);
  }
  g.cells.assign(ds.size(), Cell::kEmpty);
  g.medians.assign(ds.size(), 0);
  for (std::size_t k = 0; k < ds.size(); ++k) {
    if (ds[k].size() < kMinPoints) continue;
    // The surface nearest the room's inside hides what is behind it: the cell is what the
    // cameras saw first, the largest d of its points (a robust one: the 80th percentile).
    const double seen = Quantile(ds[k], 0.8);
    g.medians[k] = seen;
    g.cells[k] = std::abs(seen) <= o.door_plane_tolerance_m ? Cell::kPlane
                 : seen > o.door_max_proud_m                 ? Cell::kHidden
                                                             : Cell::kOff;
  }
  return g;
}

enum class Column { kUnknown, kPlane, kOff };

// A column of the band from kBand0 to door_min_top_m, read over a window of kWindow columns so
// that a leaf's plain patches (where the stereo saw too little to leave the plane) do not break
// it: off where most of what the window saw is off the plane and the column itself leans off;
// plane where most is the plane; unknown where too little was seen or it was hidden.
constexpr int kWindow = 2;  // columns each side
std::vector<Column> ClassifyColumns(const WallGrid& g, const MeasureOptions& o) {
  const int r0 = static_cast<int>(std::floor(kBand0 / kRow));
  const int r1 = std::min(g.rows, static_cast<int>(std::ceil(o.door_min_top_m / kRow)));
  std::vector<int> plane(static_cast<std::size_t>(g.cols), 0), off(static_cast<std::size_t>(g.cols), 0);
  for (int c = 0; c < g.cols; ++c)
    for (int r = r0; r < r1; ++r) {
      plane[static_cast<std::size_t>(c)] += g.at(c, r) == Cell::kPlane;
      off[static_cast<std::size_t>(c)] += g.at(c, r) == Cell::kOff;
    }
  std::vector<Column> out(static_cast<std::size_t>(g.cols), Column::kUnknown);
  for (int c = 0; c < g.cols; ++c) {
    int wp = 0, wo = 0;
    for (int k = std::max(0, c - kWindow); k <= std::min(g.cols - 1, c + kWindow); ++k) {
      wp += plane[static_cast<std::size_t>(k)];
      wo += off[static_cast<std::size_t>(k)];
    }
    const int p = plane[static_cast<std::size_t>(c)], f = off[static_cast<std::size_t>(c)];
    const double band = (2 * kWindow + 1) * (r1 - r0);
    if (wo + wp < 0.4 * band) continue;
    if (wo > wp && f >= p && f > 0) out[static_cast<std::size_t>(c)] = Column::kOff;
    else if (p > f) out[static_cast<std::size_t>(c)] = Column::kPlane;
  }
  return out;
}

// Height: the top of the points off the plane over the run, measured where the wall's plane was
// seen above it over most of the run, else a lower bound.
Measurement DoorHeight(const std::vector<WallPoint>& pts, const WallGrid& g, int c0, int c1, double rel_sigma,
                       const MeasureOptions& o) {
  const double t0 = g.t0 + c0 * kColumn, t1 = g.t0 + c1 * kColumn;
  std::vector<double> off_z;
  for (const auto& p : pts)
    if (p.t >= t0 && p.t < t1 && std::abs(p.d) > o.door_plane_tolerance_m && p.d <= o.door_max_proud_m) off_z.push_back(p.z);
  Measurement m;
  m.value = off_z.size() >= 20 ? Quantile(off_z, 0.99) : o.door_min_top_m;
  std::vector<int> plane_above(static_cast<std::size_t>(c1 - c0), 0);
  for (const auto& p : pts)
    if (p.t >= t0 && p.t < t1 && std::abs(p.d) <= o.door_plane_tolerance_m && p.z > m.value + 0.05)
      ++plane_above[static_cast<std::size_t>(std::min(c1 - c0 - 1, static_cast<int>((p.t - t0) / kColumn)))];
  const auto seen = std::count_if(plane_above.begin(), plane_above.end(), [](int n) { return n >= kMinPoints; });
  if (seen >= 0.6 * (c1 - c0)) {
    const double sd = std::hypot(m.value * rel_sigma, 0.02);  // 2 cm: the top edge of a noisy cloud
    m.lo95 = m.value - kZ95 * sd;
    m.hi95 = m.value + kZ95 * sd;
    m.basis = "the top of the surface off the plane, with the wall's plane above it";
  } else {
    m.lo95 = m.value * (1 - kZ95 * rel_sigma);
    m.basis = Format("at least: seen to %.2f m, the wall above it was not seen", m.value);
  }
  return m;
}

bool IsOpening(const WallGrid& g, int c0, int c1, const MeasureOptions& o) {
  std::vector<double> d;
  const int r1 = std::min(g.rows, static_cast<int>(std::ceil(o.door_min_top_m / kRow)));
  for (int r = 0; r < r1; ++r)
    for (int c = c0; c < c1; ++c)
      if (g.at(c, r) == Cell::kOff) d.push_back(g.medians[static_cast<std::size_t>(r * g.cols + c)]);
  return !d.empty() && Quantile(d, 0.5) < -0.15;  // deeper than any reveal: what lies beyond the doorway
}

struct Run {
  int c0, c1;       // columns [c0, c1)
  bool both_sides;  // the plane on both sides
};

// The run's edges along the wall (the columns place them only to within one): where the share of
// the band's points that are off the plane crosses halfway between its level inside the run and
// its level on the wall beside it, read in 1 cm bins over 3 cm. A leaf the stereo saw in patches
// is off the plane in only part of its points, and a noisy wall beside it in a few: the halfway
// share finds the edge between the two whatever their levels.
std::pair<double, double> DoorEdges(const std::vector<WallPoint>& pts, const WallGrid& g, const Run& run, const MeasureOptions& o) {
  constexpr double kBin = 0.01;
  constexpr int kMargin = 3;  // columns of wall read each side
  const double lo = g.t0 + (run.c0 - kMargin) * kColumn, hi = g.t0 + (run.c1 + kMargin) * kColumn;
  const int bins = static_cast<int>(std::round((hi - lo) / kBin));
  std::vector<double> off(static_cast<std::size_t>(bins), 0), all(static_cast<std::size_t>(bins), 0);
  for (const auto& p : pts) {
    if (p.t < lo || p.t >= hi || p.z < kBand0 || p.z > o.door_min_top_m || p.d > o.door_max_proud_m) continue;
    const auto k = static_cast<std::size_t>(std::min(bins - 1, static_cast<int>((p.t - lo) / kBin)));
    all[k] += 1;
    off[k] += std::abs(p.d) > o.door_plane_tolerance_m;
  }
  auto share = [&](int b0, int b1) {
    double f = 0, n = 0;
    for (int k = std::max(0, b0); k < std::min(bins, b1); ++k) {
      f += off[static_cast<std::size_t>(k)];
      n += all[static_cast<std::size_t>(k)];
    }
    return n > 0 ? f / n : 0.0;
  };
  const int per_col = static_cast<int>(std::round(kColumn / kBin)), in0 = kMargin * per_col, in1 = bins - kMargin * per_col;
  const double inside = share(in0 + (in1 - in0) / 5, in1 - (in1 - in0) / 5);
  const double beside = 0.5 * (share(0, in0 - per_col) + share(in1 + per_col, bins));
  const double half = 0.5 * (inside + beside);
  int left = in0, right = in1;
  while (left > 0 && share(left - 2, left + 1) >= half) --left;        // outwards while still the door
  while (left < in1 && share(left - 1, left + 2) < half) ++left;       // inwards while still the wall
  while (right < bins && share(right - 2, right + 1) >= half) ++right;
  while (right > left && share(right - 3, right) < half) --right;
  return {lo + left * kBin, lo + right * kBin};
}

// The door a run of columns off the plane makes, if it is a door's width and rises above the furniture.
std::optional<DoorMeasure> ReadDoor(const std::vector<WallPoint>& pts, const WallGrid& g, const Run& run, const WallMeasure& w,
                                    double rel_sigma, const MeasureOptions& o) {
  const auto [t0, t1] = DoorEdges(pts, g, run, o);
  const double width = t1 - t0;
  if (width < o.door_min_width_m || width > o.door_max_width_m) return std::nullopt;
  DoorMeasure door;
  door.height = DoorHeight(pts, g, run.c0, run.c1, rel_sigma, o);
  if (door.height.value < o.door_min_top_m) return std::nullopt;  // a panel or a low cabinet's side
  door.wall_segment = w.segment;
  door.centre = Eigen::Vector2d(-w.normal.y(), w.normal.x()) * (0.5 * (t0 + t1)) + w.normal * w.offset;
  door.kind = IsOpening(g, run.c0, run.c1, o) ? "opening" : "leaf";
  // Each edge to within about a column's width (a uniform error); the scale applies to the whole.
  const double sd = std::hypot(width * rel_sigma, std::sqrt(2.0) * kColumn / std::sqrt(12.0));
  door.width = {width, width - kZ95 * sd - 2 * o.door_edge_fattening_m, width + kZ95 * sd,
                std::string(run.both_sides ? "the wall's plane on both sides" : "the wall's plane on one side") +
                    (door.kind == "leaf" ? ", a surface off the plane between (frame included)" : ", seen through") +
                    Format("; the lower end allows %.0f cm at each edge for the stereo's fattening of the frame",
                           100 * o.door_edge_fattening_m)};
  return door;
}

}  // namespace

std::vector<DoorMeasure> FindDoors(const RoomInputs& in, const std::vector<WallMeasure>& walls, const MeasureOptions& o) {
  std::vector<DoorMeasure> doors;
  for (const WallMeasure& w : walls) {
    const std::vector<WallPoint> pts = PointsNear(in, w);
    const WallGrid g = BuildGrid(pts, o);
    if (g.rows == 0) continue;
    const std::vector<Column> cols = ClassifyColumns(g, o);
    auto column = [&](int c) { return c < 0 || c >= g.cols ? Column::kUnknown : cols[static_cast<std::size_t>(c)]; };
    for (int c = 0; c < g.cols;) {
      if (column(c) != Column::kOff) {
        ++c;
        continue;
      }
      int end = c + 1;  // runs bridge up to two other columns (a handle, a plain patch the stereo left on the plane)
      while (end < g.cols && (column(end) == Column::kOff || column(end + 1) == Column::kOff || column(end + 2) == Column::kOff))
        ++end;
      const bool plane_before = column(c - 1) == Column::kPlane || column(c - 2) == Column::kPlane;
      const bool plane_after = column(end) == Column::kPlane || column(end + 1) == Column::kPlane;
      if (plane_before || plane_after)
        if (auto door = ReadDoor(pts, g, {c, end, plane_before && plane_after}, w, in.scale_rel_sigma, o)) doors.push_back(*door);
      c = end;
    }
  }
  return doors;
}

}  // namespace metricsfm::measure_internal
