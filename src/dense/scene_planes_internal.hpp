// Internal to the scene planes of src/dense: the points they are found in (scene_planes.cpp),
// the Manhattan layout of the walls (manhattan_walls.cpp) and the walls inside it
// (inner_walls.cpp).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mvs.hpp"

namespace metricsfm::dense {

struct ScenePoint {
  Eigen::Vector3f X, n;  // world position and unit normal
  bool precise;          // matched with a low cost: texture, not a weakly textured wall's noise
};

// The frame the Manhattan walls are placed in: up, the two wall axes, the room's height range
// (floor to the 99.5 % height) and the lengths that scale with the scene.
struct WallFrame {
  Eigen::Vector3f up = Eigen::Vector3f::Zero(), a0 = Eigen::Vector3f::Zero(), a1 = Eigen::Vector3f::Zero();
  float h_lo = 0, h_hi = 0;
  float thr = 0, cell = 0, skirting = 0;
  float cos15 = 0;
  // Skirting boards stand proud of the wall along its foot: points that low are left out.
  bool AboveSkirting(const ScenePoint& p) const { return up.dot(p.X) - h_lo > skirting; }
};

// Manhattan walls: vertical planes perpendicular to the floor and to each other, one per
// direction that has a wall beyond every camera, bounded by the room's extent (0.2-99.8 % of the
// points along it, floor to the 99.5 % height). Skirting boards (up to `skirting` above the
// floor) stand proud of the wall and are left out of the placement. With `inner_walls` the walls
// inside those four follow (InnerWalls).
std::vector<ScenePlane> ManhattanWalls(const std::vector<ScenePoint>& pts, const std::vector<Eigen::Vector3f>& centers,
                                       const ScenePlane& floor, float thr, float cell, float skirting, bool inner_walls = true);

// The walls inside the Manhattan walls `outer` (frame `f`, its axes set): faces of what stands on
// the floor and rises most of the way up what is seen, such as the inner corner of an L-shaped
// room, a chimney breast or a tall cupboard. Such a face is found where the floor's points end
// along a level that precise points facing the room pile up at; it is bounded to that stretch
// and to its points' height. Without it the fill would give a uniform face, seen in front of
// an outer wall, that wall's depth behind it.
std::vector<ScenePlane> InnerWalls(const std::vector<ScenePoint>& pts, const WallFrame& f,
                                   const std::vector<ScenePlane>& outer);

}  // namespace metricsfm::dense
