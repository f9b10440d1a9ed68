// A room's floor plan from its measurements (docs/measure.md): the outline's sides drawn by what
// they rest on (a wall seen, a wall extrapolated, the floor's extent where no wall was found),
// each wall's length, the doors, and dimension lines for the width and the length with their 95 % intervals
// ("4.21 m +- 0.06"). Drawn in metres in the metric model's frame, as SVG (WS/metric/floor_plan.svg)
// and as DXF (floor_plan.dxf, through Debian's dxflib; $INSUNITS = metres, so CAD programs open it
// at the right scale).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "metricsfm/measure.hpp"

namespace metricsfm {

// Layers, as the DXF names them.
// A door is its opening (a line across the wall's gap, drawn over the wall) and its leaf with
// the leaf's swing (a quarter circle into the room), each labelled with its width.
enum class PlanLayer { kWallSeen, kWallExtrapolated, kOpenSide, kDimension, kText, kDoorOpening, kDoor };
// "WALLS", "WALLS_EXTRAPOLATED", "OPEN_SIDES", "DIMENSIONS", "TEXT", "DOOR_OPENINGS", "DOORS"
const char* PlanLayerName(PlanLayer layer);

struct PlanLine {
  Eigen::Vector2d a, b;
  PlanLayer layer = PlanLayer::kWallSeen;
};

struct PlanText {
  Eigen::Vector2d at;        // the text's centre
  double height = 0.12;      // metres
  double angle_deg = 0;      // counter-clockwise from +x
  std::string text;
};

// A dimension: the measured points a and b, the dimension line through `line_a` and `line_b`
// (parallel to a-b, beside the room), with its label.
struct PlanDimension {
  Eigen::Vector2d a, b, line_a, line_b;
  std::string label;
};

struct FloorPlan {
  std::vector<PlanLine> lines;
  std::vector<PlanDimension> dimensions;
  std::vector<PlanText> texts;
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();  // of everything drawn
};

// "4.21 m +- 0.06" (the interval's half width), "at least 3.36 m" for a lower bound; "" unknown.
std::string PlanLabel(const Measurement& m, const char* unit = "m");

// Throws kBadInput when the room has no outline.
FloorPlan BuildFloorPlan(const RoomMeasurements& room);
// A self-contained SVG page, 1 m = `px_per_m` pixels, north (+y) up, with a 1 m scale bar.
std::string FloorPlanSvg(const FloorPlan& plan, const std::string& title, double px_per_m = 100);
// DXF R2000 (AC1015), metres; written to a temporary name and renamed.
void WriteFloorPlanDxf(const FloorPlan& plan, const std::filesystem::path& file);

}  // namespace metricsfm
