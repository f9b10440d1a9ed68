// Headless Chromium for the tests that open the HTML reports in a real browser.
#pragma once

#include <filesystem>
#include <string>

namespace metricsfm::test {

// The chromium binary, or "" when it is not installed.
std::string Chromium();

// Screenshot (`png`) and DOM (`dom`) of `page` through headless Chromium; false when it fails to run.
bool RenderInChromium(const std::filesystem::path& page, const std::filesystem::path& png, std::string& dom);

// Opens a copy of `page` with `script` appended in headless Chromium (WebGL through its software
// renderer) and returns the text the script left in an element with id "probe", or "" when
// Chromium failed or the element is absent. The script runs after the page's own scripts; it
// should add the element on the window's load event. Files go to `work`.
std::string ProbeInChromium(const std::filesystem::path& page, const std::string& script, const std::filesystem::path& work);

}  // namespace metricsfm::test
