// Headless Chromium for the tests that open the HTML reports in a real browser.
#pragma once

#include <filesystem>
#include <string>

namespace metricsfm::test {

// The chromium binary, or "" when it is not installed.
std::string Chromium();

// Screenshot (`png`) and DOM (`dom`) of `page` through headless Chromium; false when it fails to run.
bool RenderInChromium(const std::filesystem::path& page, const std::filesystem::path& png, std::string& dom);

}  // namespace metricsfm::test
