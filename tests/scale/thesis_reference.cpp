// The thesis's averaging: arithmetic means of ratios, per room and over rooms.
#include "thesis_reference.hpp"

#include "metricsfm/error.hpp"

namespace metricsfm {

double ThesisClassScale(double measured_height, double reference_height) {
  if (!(reference_height > 0)) throw Error(ErrorKind::kInternal, "reference height must be positive");
  return measured_height / reference_height;
}

double ThesisRoomScale(const std::vector<std::pair<double, double>>& measured_and_reference) {
  if (measured_and_reference.empty()) throw Error(ErrorKind::kInternal, "a room needs at least one class");
  double sum = 0;
  for (const auto& [measured, reference] : measured_and_reference) sum += ThesisClassScale(measured, reference);
  return sum / static_cast<double>(measured_and_reference.size());
}

double ThesisOverallScale(const std::vector<double>& room_scales) {
  if (room_scales.empty()) throw Error(ErrorKind::kInternal, "no rooms");
  double sum = 0;
  for (double s : room_scales) sum += s;
  return sum / static_cast<double>(room_scales.size());
}

}  // namespace metricsfm
