// Internal to src/floorplan: how a dimension is drawn (shared by the SVG and DXF writers, so both
// show the same lines) and the angle at which a label along a line reads left to right.
#pragma once

#include <array>
#include <utility>

#include "metricsfm/floorplan.hpp"

namespace metricsfm::floorplan {

// The direction of `along` in degrees, folded into (-90, 90] so that text never reads upside down.
double ReadableAngleDeg(const Eigen::Vector2d& along);

struct DimensionDrawing {
  // Two extension lines, the dimension line, and a 45-degree tick at each end, as architects draw them.
  std::array<std::pair<Eigen::Vector2d, Eigen::Vector2d>, 5> lines;
  Eigen::Vector2d label_at;
  double label_angle_deg = 0;
  static constexpr double kLabelHeight = 0.14;  // metres
};
DimensionDrawing DrawDimension(const PlanDimension& d);

}  // namespace metricsfm::floorplan
