// Internal to src/measure: the floor outline as a polygon in the room's axes, rectilinear but for
// the walls at an angle to both.
#pragma once

#include <Eigen/Core>
#include <vector>


namespace metricsfm::measure_internal {

// A wall along one of the room's axes, in the room's (u, v) frame: it stands on the line
// coordinate[axis] = offset and reaches from lo to hi along the other axis.
struct AxisWall {
  int axis = 0;  // 0: a line u = offset (its normal along the first axis); 1: v = offset
  double offset = 0, lo = 0, hi = 0;
  int id = -1;   // the caller's index
};

// A wall at an angle to both axes: the ends of its seen extent in (u, v).
struct ObliqueWall {
  Eigen::Vector2d from, to;
  int id = -1;   // the caller's index
};

// What the outline is built from: the bounding rectangle (the two spans), the walls along the axes,
// and the points that show where the room is (floor, ceiling, furniture; not the walls).
struct OutlineInputs {
  double lo[2] = {0, 0}, hi[2] = {0, 0};  // the bounding rectangle along u and v
  std::vector<AxisWall> walls;
  std::vector<ObliqueWall> oblique;
  std::vector<Eigen::Vector2d> evidence;  // (u, v)
  std::vector<Eigen::Vector2d> vertical;  // (u, v) of every vertical segment's points above the skirting:
                                          // a wall broken into fragments too short to fit still closes a side
  int bound[2][2] = {{-1, -1}, {-1, -1}};  // the bounding walls' ids: [axis][low side, high side], -1 none
};

struct OutlineSide {
  Eigen::Vector2d from, to;  // (u, v), the room on the left
  int wall = -1;             // the AxisWall id it rests on, -1 for none
};

// The bounding rectangle with the corners cut away that walls close off and nothing of the room
// fills (an L-shaped room, a room round a chimney breast or a lift shaft): counter-clockwise from
// the corner (lo, lo) when it is in the room. The rectangle itself when no corner is closed off.
std::vector<OutlineSide> RectilinearOutline(const OutlineInputs& in);

// The outline less what each oblique wall closes off (oblique.cpp): along the wall's line, where
// the outline's corners behind it form one run, the wall or vertical points on the line close 70 %
// of the cut and nothing of the room fills the part behind. A side without a wall that a cut leaves
// as a sliver is dropped (a wall not square to the others replaces the floor's extent there).
void CutObliqueWalls(const OutlineInputs& in, std::vector<OutlineSide>& sides);

}  // namespace metricsfm::measure_internal
