// The measure stage's options: their checks and their list for report.json.
#include "metricsfm/error.hpp"
#include "metricsfm/measure.hpp"

namespace metricsfm {

void MeasureOptions::Check() const {
  CheckPositive("MeasureOptions.min_wall_top_m", min_wall_top_m);
  CheckPositive("MeasureOptions.min_wall_height_m", min_wall_height_m);
  CheckPositive("MeasureOptions.min_wall_length_m", min_wall_length_m);
  CheckRange("MeasureOptions.min_corner_wall_length_m", min_corner_wall_length_m, 0.05, min_wall_length_m);
  CheckRange("MeasureOptions.manhattan_tolerance_deg", manhattan_tolerance_deg, 0.1, 44.9);
  CheckRange("MeasureOptions.full_view_fraction", full_view_fraction, 0.01, 1.0);
  CheckNonNegative("MeasureOptions.floor_support_m", floor_support_m);
  CheckPositive("MeasureOptions.door_min_width_m", door_min_width_m);
  CheckRange("MeasureOptions.door_max_width_m", door_max_width_m, door_min_width_m, 10.0);
  CheckPositive("MeasureOptions.door_min_top_m", door_min_top_m);
  CheckRange("MeasureOptions.door_plane_tolerance_m", door_plane_tolerance_m, 0.001, 0.5);
  CheckRange("MeasureOptions.door_max_proud_m", door_max_proud_m, door_plane_tolerance_m, 0.5);
  CheckNonNegative("MeasureOptions.door_edge_fattening_m", door_edge_fattening_m);
}

OptionList MeasureOptions::ToList() const {
  return OptionList()
      .Add("min_wall_top_m", min_wall_top_m)
      .Add("min_wall_height_m", min_wall_height_m)
      .Add("min_wall_length_m", min_wall_length_m)
      .Add("min_corner_wall_length_m", min_corner_wall_length_m)
      .Add("manhattan_tolerance_deg", manhattan_tolerance_deg)
      .Add("full_view_fraction", full_view_fraction)
      .Add("floor_support_m", floor_support_m)
      .Add("door_min_width_m", door_min_width_m)
      .Add("door_max_width_m", door_max_width_m)
      .Add("door_min_top_m", door_min_top_m)
      .Add("door_plane_tolerance_m", door_plane_tolerance_m)
      .Add("door_max_proud_m", door_max_proud_m)
      .Add("door_edge_fattening_m", door_edge_fattening_m);
}

}  // namespace metricsfm
