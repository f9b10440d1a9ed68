// Internal to src/measure: what room.cpp and doors.cpp both use.
#pragma once

#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace metricsfm::measure_internal {

constexpr double kZ95 = 1.959964;  // a normal's 97.5 % quantile: 95 % intervals

// The q-quantile of v (NaN when empty).
inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// printf for the bases' sentences.
inline std::string Format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

}  // namespace metricsfm::measure_internal
