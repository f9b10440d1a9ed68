// Room measurements from a metric model (docs/measure.md): width and length (the two principal
// spans of the floor, between the bounding walls), ceiling height, floor area, the walls and the
// floor outline, each figure with a 95 % interval that combines the scale's uncertainty with the
// geometric fit's own spread, and the basis it rests on.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "metricsfm/options.hpp"
#include "metricsfm/segment.hpp"

namespace metricsfm {

struct MeasureOptions {
  // A wall reaches above every table, desk and sofa back; its lower part is often hidden behind
  // them, and the cameras seldom see it up to the ceiling.
  double min_wall_top_m = 1.2;      // a vertical segment whose top (95th percentile) is lower is furniture
  double min_wall_height_m = 0.5;   // ... as is one spanning less height
  double min_wall_length_m = 1.0;   // ... or one shorter along the floor (a shelf, a cabinet side)
  // A wall closing off a corner of the bounding rectangle (an L-shaped room's inner walls) may be
  // shorter: the segmentation loses up to 0.2 m at each end of a wall, where it meets another.
  double min_corner_wall_length_m = 0.5;
  double manhattan_tolerance_deg = 10.0;  // walls within this of the room's two axes bound it
  double full_view_fraction = 0.8;  // a wall seen over this share of its side is "seen"; less: extrapolated
  double floor_support_m = 0.3;     // a bounding wall needs floor points within this of it (not a wall seen
                                    // through a doorway)
  // Doors: a floor-standing stretch of a bounding wall whose surface leaves the wall's plane (a
  // leaf proud of it or set back in a reveal, an opening that shows what lies behind) between
  // stretches of the plane itself. Widths are those of doors and double doors (DIN 18101: 0.635-
  // 1.26 m leaves, plus frames); the part seen must reach door_min_top_m, above any cabinet.
  double door_min_width_m = 0.6;
  double door_max_width_m = 1.5;
  double door_min_top_m = 1.4;
  double door_plane_tolerance_m = 0.02;  // within this of the plane, a point is the wall itself
  double door_max_proud_m = 0.08;        // a leaf and its frame stand at most this far into the room
  // Window stereo fattens a surface nearer the cameras over the one behind it: a door's frame
  // spreads over the wall beside it. The width's interval reaches this much lower at each edge
  // (measured on generated rooms: doors read 7-17 cm wider than leaf and frame, docs/measure.md).
  double door_edge_fattening_m = 0.08;

  void Check() const;               // kUsage naming the option
  OptionList ToList() const;
};

// One figure in metres (m2 for areas). hi95 is NaN for a lower bound (a room not fully seen).
struct Measurement {
  double value = std::numeric_limits<double>::quiet_NaN();
  double lo95 = std::numeric_limits<double>::quiet_NaN();
  double hi95 = std::numeric_limits<double>::quiet_NaN();
  std::string basis;                // what it rests on, or why it is missing
  bool known() const { return value == value; }
};

struct WallMeasure {
  int segment = -1;                 // its segment id
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();  // horizontal, pointing into the room
  double offset = 0;                // normal . (x, y) = offset on the wall plane (metres)
  double length = 0;                // the side of the outline it bounds
  double seen_length = 0;           // how far along it its points reach
  double seen_fraction = 0;
  double rms = 0;                   // the points' distance from the plane
  bool seen = false;                // seen over full_view_fraction of its side
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();  // its side of the outline,
                                    // counter-clockwise; both zero when the outline is unknown
};

// A door in a bounding wall. Its width is the stretch off the wall's plane, frame included; its
// height is measured where the wall was seen above it, else a lower bound (hi95 NaN).
struct DoorMeasure {
  int wall_segment = -1;            // the bounding wall it is in
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // on the floor, metric frame
  std::string kind;                 // "leaf" (a surface in front of or behind the plane) or "opening" (seen through)
  Measurement width, height;
};

struct RoomMeasurements {
  Measurement width, length;        // shorter and longer principal span
  Measurement ceiling_height, floor_area;
  std::vector<WallMeasure> walls;   // the bounding walls found, in outline order (more than four where
                                    // walls close off a corner of the bounding rectangle: an L-shaped room)
  std::vector<DoorMeasure> doors;   // in the bounding walls, by wall then along it
  std::vector<Eigen::Vector2d> outline;  // floor polygon, counter-clockwise, metric frame (metres)
  bool outline_complete = false;    // every side from a wall (else the part seen)
  double axis_deg = 0;              // the room's first axis, degrees from the model's x axis
  std::vector<std::string> warnings;
};

struct RoomInputs {
  std::vector<Eigen::Vector3f> points;  // metric frame: z up, floor at z = 0, metres
  std::vector<int> labels;              // segment id per point, -1 for none
  std::vector<PlaneSegment> segments;   // their classes (kind, is_floor, is_ceiling), by id
  double scale_rel_sigma = 0;           // the scale's sigma over the scale
};

// Throws kBadInput when the labels do not match the points.
RoomMeasurements MeasureRoom(const RoomInputs& inputs, const MeasureOptions& options = {});

}  // namespace metricsfm
