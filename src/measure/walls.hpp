// Internal to src/measure: the walls among the vertical segments, as lines in plan.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "metricsfm/measure.hpp"

namespace metricsfm::measure_internal {

constexpr double kPi = 3.14159265358979323846;

struct WallFit {
  int segment = -1;
  Eigen::Vector2d normal, tangent, centre;
  double rms = 0, t_lo = 0, t_hi = 0, weight = 0;
};

// A segment's points as a wall: its plan line (PCA), spread and extent; none when it is lower,
// shorter in height or shorter along the floor (min_length) than a wall.
std::optional<WallFit> FitWall(const std::vector<Eigen::Vector3d>& pts, int id, const MeasureOptions& o, double min_length);

// The room's first axis (radians, [0, pi/2)) from the walls' normals.
double AxisAngle(const std::vector<WallFit>& walls, double tolerance_deg);

// Whether a wall's normal lies within manhattan_tolerance_deg of `axis` (either way along it).
bool FacesAlong(const WallFit& w, const Eigen::Vector2d& axis, const MeasureOptions& o);

// A vertical segment's points split where it turns a shallow corner (walls.cpp): region growing
// runs on across a crease whose normals turn little from one voxel to the next (a wall and a wall
// across the corner at 30-60 degrees to it), so one segment can hold both faces. The segment
// itself when it is one plane.
std::vector<std::vector<Eigen::Vector3d>> SplitAtCreases(const std::vector<Eigen::Vector3d>& pts, double tolerance_deg);

}  // namespace metricsfm::measure_internal
