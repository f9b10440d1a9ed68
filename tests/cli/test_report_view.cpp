// The demo room's run page (WS/report.html as `metricsfm run` wrote it) opened in headless
// Chromium: its 3D view draws the metric cloud, and two clicks on opposite walls read the room's
// span with its error bar. The page stays under the issue's 25 MB.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "metricsfm/io/atomic_file.hpp"
#include "support/chromium.hpp"
#include "support/demo_room.hpp"

namespace fs = std::filesystem;
using namespace metricsfm;

TEST(ReportView, TwoClicksOnTheDemoRoomsWallsReadItsSpan) {
  METRICSFM_REQUIRE_DEMO(demo);
  const fs::path page = demo.ws / "report.html";
  ASSERT_TRUE(fs::is_regular_file(page));
  EXPECT_LT(fs::file_size(page), 25u << 20) << "the run page must stay under 25 MB";
  if (test::Chromium().empty()) GTEST_SKIP() << "chromium is not installed (Debian package 'chromium', tools/setup.sh): browser test skipped";
  if (ReadFileToString(page).find("id='view3d-canvas'") == std::string::npos)
    GTEST_SKIP() << "the page has no 3D view (libjs-three not installed: tools/setup.sh)";
  // The outline's two sides farthest apart in x, clicked at their middle 1.5 m up (above the
  // furniture; the default view looks over the near wall at both).
  const auto room = nlohmann::json::parse(ReadFileToString(demo.ws / "metric" / "room.json"));
  ASSERT_EQ(room["outline"].size(), 4u) << room.dump();
  std::array<Eigen::Vector2d, 4> mid;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& a = room["outline"][i];
    const auto& b = room["outline"][(i + 1) % 4];
    mid[i] = 0.5 * Eigen::Vector2d(a[0].get<double>() + b[0].get<double>(), a[1].get<double>() + b[1].get<double>());
  }
  const std::size_t first = std::abs(mid[0].x() - mid[2].x()) > std::abs(mid[1].x() - mid[3].x()) ? 0 : 1;
  const Eigen::Vector2d a = mid[first], b = mid[first + 2];
  char script[1200];
  std::snprintf(script, sizeof script, R"JS(
window.addEventListener('load', function () {
  var out = document.createElement('pre'); out.id = 'probe'; document.body.appendChild(out);
  var v = window.metricsfmView;
  if (!v || !v.ready) { out.textContent = 'no view'; return; }
  var r = {drawn: v.drawnPixels(), points: v.points};
  v.click.apply(null, v.project(%.4f, %.4f, 1.5));
  v.click.apply(null, v.project(%.4f, %.4f, 1.5));
  r.distance = v.distance; r.halfwidth95 = v.halfwidth95;
  out.textContent = JSON.stringify(r);
});)JS",
                a.x(), a.y(), b.x(), b.y());
  test::TempDir tmp;
  const std::string probe = test::ProbeInChromium(page, script, tmp / "chromium");
  ASSERT_FALSE(probe.empty() || probe == "no view") << "chromium did not draw the view: " << probe;
  const auto r = nlohmann::json::parse(probe);
  EXPECT_GT(r["drawn"].get<int>(), 50000) << "the canvas shows the room";
  ASSERT_TRUE(r["distance"].is_number()) << "two clicks on the walls picked no points: " << probe;
  const double d = r["distance"].get<double>(), span = (a - b).norm();
  std::printf("demo room: clicked %.3f m +- %.3f between walls %.3f m apart\n", d, r["halfwidth95"].get<double>(), span);
  EXPECT_NEAR(d, span, 0.06) << "the points under the clicks are on the two walls";
  // The error bar: the scale's share of the distance, widened by at most 2 cm of noise per point.
  const auto transform = nlohmann::json::parse(ReadFileToString(demo.ws / "metric" / "transform.json"));
  const double rel = transform["scale_sigma"].get<double>() / transform["scale"].get<double>();
  const double hw = r["halfwidth95"].get<double>();
  EXPECT_GE(hw, 1.96 * rel * d - 1e-9);
  EXPECT_LE(hw, 1.96 * std::sqrt(std::pow(rel * d, 2) + 2 * 0.02 * 0.02));
}
