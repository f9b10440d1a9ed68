// The thesis's own averaging (Kadamen 2015, Tables 4.1 and 4.3), kept beside its regression
// test: per class, scale = average measured height / reference height; per room, the mean of
// its classes' scales; overall, the mean of the rooms. (That "scale" is model/metric, the
// inverse of ours.)
#pragma once

#include <utility>
#include <vector>

namespace metricsfm {

double ThesisClassScale(double measured_height, double reference_height);
double ThesisRoomScale(const std::vector<std::pair<double, double>>& measured_and_reference);
double ThesisOverallScale(const std::vector<double>& room_scales);

}  // namespace metricsfm
