// Internal to the scene planes of src/dense: the points they are found in (scene_planes.cpp)
// and the Manhattan layout of the walls (manhattan_walls.cpp).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mvs.hpp"

namespace metricsfm::dense {

struct ScenePoint {
  Eigen::Vector3f X, n;  // world position and unit normal
  bool precise;          // matched with a low cost: texture, not a weakly textured wall's noise
};

// Manhattan walls: vertical planes perpendicular to the floor and to each other, one per
// direction that has a wall beyond every camera, bounded by the room's extent (0.2-99.8 % of the
// points along it, floor to the 99.5 % height). Skirting boards (up to `skirting` above the
// floor) stand proud of the wall and are left out of the placement.
std::vector<ScenePlane> ManhattanWalls(const std::vector<ScenePoint>& pts, const std::vector<Eigen::Vector3f>& centers,
                                       const ScenePlane& floor, float thr, float cell, float skirting);

}  // namespace metricsfm::dense
