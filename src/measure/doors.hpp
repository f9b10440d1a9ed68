// Internal to src/measure: doors in the bounding walls.
#pragma once

#include <vector>

#include "metricsfm/measure.hpp"

namespace metricsfm::measure_internal {

// Each bounding wall is read as a grid over (along the wall, height) of the points near its
// plane: a cell is the plane itself, off it (in front by up to door_max_proud_m, or behind it),
// hidden (something further in front) or empty. A door is a floor-standing run of columns off the
// plane, door_min_width_m to door_max_width_m wide, reaching door_min_top_m, with the plane on at
// least one side; its height is where the plane resumes above it, if the wall was seen there.
std::vector<DoorMeasure> FindDoors(const RoomInputs& in, const std::vector<WallMeasure>& walls, const MeasureOptions& o);

}  // namespace metricsfm::measure_internal
