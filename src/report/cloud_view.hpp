// Internal to src/report: the run page's 3D view section (the canvas, its controls, the cloud as
// a data block, three.js and the view's script inlined).
#pragma once

#include <string>

#include "metricsfm/report.hpp"

namespace metricsfm::report {

// The section's HTML; when `cloud` is empty or `three_js` is, a note saying why there is no view
// (`reason`, or a default naming what is missing).
std::string CloudViewSection(const ViewCloud& cloud, const std::string& three_js, const std::string& reason);

// RFC 4648 base64 of `bytes`.
std::string Base64(const std::string& bytes);

}  // namespace metricsfm::report
