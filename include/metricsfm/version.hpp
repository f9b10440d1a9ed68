#pragma once

namespace metricsfm {
inline constexpr const char* kVersion = "0.1.0";
}  // namespace metricsfm
