// The run page's 3D view: the cloud packed into the page and read back, the subsample, the
// error bar's point noise, what the page says without a view, and the view itself in headless
// Chromium (the canvas drew the cloud; two scripted clicks read the expected distance).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <regex>

#include "cloud_view.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/pipeline/scale_stage.hpp"
#include "metricsfm/report.hpp"
#include "support/chromium.hpp"
#include "support/test_util.hpp"

namespace fs = std::filesystem;
using namespace metricsfm;
using metricsfm::test::TempDir;

namespace {

bool Contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// A 4 x 3 m floor every 2 cm with a deterministic +-5 mm ripple, red, and a 4 m wall along y = 3.
ViewCloud FloorAndWall() {
  ViewCloud c;
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j <= 150; ++j) {
      c.positions.emplace_back(0.02f * i, 0.02f * j, 0.005f * std::sin(1.7f * i + 0.9f * j));
      c.colors.push_back({200, 30, 30});
      c.classes.push_back(ViewClass::kFloor);
    }
  for (int i = 0; i <= 200; ++i)
    for (int k = 0; k <= 120; ++k) {
      c.positions.emplace_back(0.02f * i, 3.0f, 0.02f * k);
      c.colors.push_back({40, 40, 200});
      c.classes.push_back(ViewClass::kVertical);
    }
  c.scale_rel_sigma = 0.01;
  return c;
}

std::string Between(const std::string& s, const std::string& open, const std::string& close) {
  const std::size_t a = s.find(open);
  if (a == std::string::npos) return "";
  const std::size_t b = s.find(close, a + open.size());
  return b == std::string::npos ? "" : s.substr(a + open.size(), b - a - open.size());
}

std::string DecodeBase64(const std::string& text) {
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned v = 0;
  int bits = 0;
  for (char ch : text) {
    const std::size_t d = alphabet.find(ch);
    if (d == std::string::npos) continue;  // '=' padding
    v = (v << 6) | static_cast<unsigned>(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((v >> bits) & 0xff));
    }
  }
  return out;
}

}  // namespace

TEST(CloudView, Base64OfTheRfcVectors) {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},        {"foo", "Zm9v"},
                                                         {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="}, {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : vectors) EXPECT_EQ(report::Base64(in), out) << in;
  EXPECT_EQ(report::Base64(std::string("\xff\x00\x10", 3)), "/wAQ");
}

TEST(CloudView, SubsampleIsEvenReproducibleAndKeepsEachPointsColourAndClass) {
  ViewCloud c;
  for (int i = 0; i < 5000; ++i) {
    c.positions.emplace_back(static_cast<float>(i), 0.f, 0.f);
    c.colors.push_back({static_cast<std::uint8_t>(i % 251), 0, 0});
    c.classes.push_back(static_cast<ViewClass>(i % 6));
  }
  const ViewCloud a = SubsampleViewCloud(c, 1000), b = SubsampleViewCloud(c, 1000);
  ASSERT_EQ(a.positions.size(), 1000u);
  EXPECT_EQ(a.source_points, 5000u);
  EXPECT_EQ(a.positions, b.positions);
  double mean = 0;
  int first_half = 0;
  for (std::size_t k = 0; k < a.positions.size(); ++k) {
    const int i = static_cast<int>(a.positions[k].x());
    EXPECT_EQ(a.colors[k][0], i % 251);
    EXPECT_EQ(static_cast<int>(a.classes[k]), i % 6);
    if (k) {
      EXPECT_GT(a.positions[k].x(), a.positions[k - 1].x()) << "points keep the cloud's order, each once";
    }
    mean += i / 1000.0;
    first_half += i < 2500;
  }
  EXPECT_NEAR(mean, 2500, 200) << "an even draw, not the cloud's first points";
  EXPECT_NEAR(first_half, 500, 60);
  const ViewCloud all = SubsampleViewCloud(c, 5000);
  EXPECT_EQ(all.positions, c.positions);
  EXPECT_EQ(all.source_points, 5000u);
}

TEST(CloudView, FloorPointSigmaIsTheFloorsRobustSpread) {
  ViewCloud c;
  for (int i = 0; i < 4000; ++i) {
    const float z = 0.004f * std::sqrt(-2 * std::log((i + 0.5f) / 4000.f)) * std::cos(2.399963f * i);  // ~N(0, 4 mm)
    c.positions.emplace_back(0.f, 0.f, z);
    c.classes.push_back(ViewClass::kFloor);
  }
  for (int i = 0; i < 500; ++i) {  // furniture far from the floor must not count
    c.positions.emplace_back(0.f, 0.f, 0.75f);
    c.classes.push_back(ViewClass::kHorizontal);
  }
  EXPECT_NEAR(FloorPointSigma(c), 0.004, 0.0005);
  c.classes.assign(c.positions.size(), ViewClass::kVertical);
  EXPECT_EQ(FloorPointSigma(c), 0.0) << "no floor, no figure";
}

TEST(CloudView, PageCarriesTheCloudAndEscapesTheScripts) {
  RunReportInputs in;
  in.cloud = FloorAndWall();
  const std::size_t n = in.cloud.positions.size();
  in.three_js = "var THREE_MARK = '</script><!-- x';";
  const std::string page = RenderRunReport(in);
  EXPECT_TRUE(Contains(page, "<canvas id='view3d-canvas'"));
  EXPECT_TRUE(Contains(page, "var THREE_MARK = '<\\/script><\\!-- x';")) << "the inlined script cannot end its element";
  const auto meta = nlohmann::json::parse(Between(page, "<script type='application/json' id='view3d-meta'>", "</script>"));
  EXPECT_EQ(meta["points"].get<std::size_t>(), n);
  EXPECT_NEAR(meta["point_sigma_m"].get<double>(), FloorPointSigma(in.cloud), 1e-12);
  const std::string packed = DecodeBase64(Between(page, "id='view3d-points'>", "</script>"));
  ASSERT_EQ(packed.size(), 10 * n);
  const double step = meta["step"].get<double>();
  EXPECT_LT(step, 1e-4 + 4.0 / 65535);
  for (std::size_t i = 0; i < n; i += 997) {  // every point's position within half a step, its colour and class
    for (int k = 0; k < 3; ++k) {
      const unsigned q = static_cast<unsigned char>(packed[6 * i + 2 * k]) | static_cast<unsigned char>(packed[6 * i + 2 * k + 1]) << 8;
      EXPECT_NEAR(meta["origin"][k].get<double>() + step * q, in.cloud.positions[i][k], step / 2 + 1e-6) << i;
    }
    EXPECT_EQ(static_cast<unsigned char>(packed[6 * n + 3 * i]), in.cloud.colors[i][0]);
    EXPECT_EQ(static_cast<int>(packed[9 * n + i]), static_cast<int>(in.cloud.classes[i]));
  }
  in.three_js.clear();
  const std::string without = RenderRunReport(in);
  EXPECT_TRUE(Contains(without, "No 3D view: three.js (Debian package libjs-three) was not found"));
  EXPECT_FALSE(Contains(without, "<script"));
}

namespace {

void WriteText(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  WriteFileAtomically(p, [&](std::ofstream& f) { f << s; }, false);
}

// A workspace with a metric cloud: the floor (segment 0) and the wall (segment 1) of FloorAndWall.
void MetricWorkspace(const fs::path& ws, const std::string& status) {
  const ViewCloud v = FloorAndWall();
  PointCloud cloud;
  cloud.positions = v.positions;
  cloud.colors = v.colors;
  ScalarField& labels = cloud.AddField("segment", PlyType::kInt32);
  for (ViewClass c : v.classes) labels.values.push_back(c == ViewClass::kFloor ? 0 : 1);
  WritePly(cloud, ws / "metric" / "segments.ply");
  WriteText(ws / "aligned" / "segments.json", R"({"segments": [
    {"id": 0, "class": "horizontal", "normal": [0, 0, 1], "centroid": [2, 1.5, 0], "height": 0.0, "height_spread": 0.004,
     "extent": [4, 3, 0], "area": 12, "num_points": 30351, "is_floor": true, "is_ceiling": false},
    {"id": 1, "class": "vertical", "normal": [0, -1, 0], "centroid": [2, 3, 1.2], "height": 1.2, "height_spread": 0.7,
     "extent": [4, 2.4, 0], "area": 9.6, "num_points": 24321, "is_floor": false, "is_ceiling": false}]})");
  WriteText(ws / "metric" / "transform.json", R"({"scale": 0.5, "scale_sigma": 0.005, "scale_interval95": [0.49, 0.51], "posterior": 0.93, "status": ")" +
                                                  status + R"(", "reason": "two readings", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})");
}

}  // namespace

TEST(CloudView, RunReportDrawsTheMetricCloudOrSaysWhyNot) {
  TempDir tmp;
  MetricWorkspace(tmp / "ok", "ok");
  const std::string page = ReadFileToString(RunReport(Workspace(tmp / "ok")));
  const auto meta = nlohmann::json::parse(Between(page, "id='view3d-meta'>", "</script>"));
  EXPECT_EQ(meta["points"].get<std::size_t>(), FloorAndWall().positions.size());
  EXPECT_NEAR(meta["scale_rel_sigma"].get<double>(), 0.01, 1e-12);
  const std::string packed = DecodeBase64(Between(page, "id='view3d-points'>", "</script>"));
  ASSERT_EQ(packed.size(), 10 * meta["points"].get<std::size_t>());
  EXPECT_EQ(static_cast<int>(packed[9 * meta["points"].get<std::size_t>()]), static_cast<int>(ViewClass::kFloor));
  EXPECT_EQ(static_cast<int>(packed.back()), static_cast<int>(ViewClass::kVertical)) << "labels map to the segments' classes";
  // The cap holds: a smaller page from an even subsample.
  ReportOptions few;
  few.max_view_points = 5000;
  const std::string small = ReadFileToString(RunReport(Workspace(tmp / "ok"), few));
  EXPECT_TRUE(Contains(small, "5000 points shown of 54672 (an even subsample)"));
  few.max_view_points = 10;
  EXPECT_THROW(RunReport(Workspace(tmp / "ok"), few), Error);

  MetricWorkspace(tmp / "undetermined", "undetermined");
  EXPECT_TRUE(Contains(ReadFileToString(RunReport(Workspace(tmp / "undetermined"))), "No 3D view: the scale is undetermined"));
  setenv("METRICSFM_THREE_JS_DIR", (tmp / "nowhere").c_str(), 1);
  const std::string no_three = ReadFileToString(RunReport(Workspace(tmp / "ok")));
  unsetenv("METRICSFM_THREE_JS_DIR");
  EXPECT_TRUE(Contains(no_three, "No 3D view: three.js was not found (install Debian"));
}

TEST(CloudView, ChromiumDrawsTheCloudAndTwoClicksReadTheDistance) {
  if (test::Chromium().empty()) GTEST_SKIP() << "chromium is not installed (Debian package 'chromium', tools/setup.sh): browser test skipped";
  if (!fs::exists("/usr/share/javascript/three/three.min.js"))
    GTEST_SKIP() << "three.js is not installed (Debian package 'libjs-three', tools/setup.sh): browser test skipped";
  TempDir tmp;
  MetricWorkspace(tmp / "ws", "ok");
  const fs::path page = RunReport(Workspace(tmp / "ws"));
  // Two clicks at the floor's (0.5, 1.5) and (3.5, 1.5), a drag that must not measure, a third
  // click that starts a new measurement.
  const std::string script = R"JS(
window.addEventListener('load', function () {
  var out = document.createElement('pre'); out.id = 'probe'; document.body.appendChild(out);
  var v = window.metricsfmView;
  if (!v || !v.ready) { out.textContent = 'no view: ' + document.getElementById('view3d-status').textContent; return; }
  var canvas = document.getElementById('view3d-canvas');
  function fire(type, p) { canvas.dispatchEvent(new PointerEvent(type, {clientX: p[0], clientY: p[1], bubbles: true, pointerId: 1, isPrimary: true})); }
  function tap(p) { fire('pointerdown', p); fire('pointerup', p); }
  var r = {drawn: v.drawnPixels()};
  var a = v.project(0.5, 1.5, 0), b = v.project(3.5, 1.5, 0);
  tap(a); tap(b);
  r.distance = v.distance; r.halfwidth95 = v.halfwidth95;
  r.readout = document.getElementById('view3d-distance').textContent;
  fire('pointerdown', a); fire('pointerup', [a[0] + 40, a[1]]);
  r.after_drag = v.distance;
  tap(a);
  r.after_third = v.distance;
  out.textContent = JSON.stringify(r);
});)JS";
  const std::string probe = test::ProbeInChromium(page, script, tmp / "chromium");
  ASSERT_FALSE(probe.empty()) << "chromium did not run the page's script";
  ASSERT_EQ(probe.rfind("no view", 0), std::string::npos) << probe;
  const auto r = nlohmann::json::parse(probe);
  EXPECT_GT(r["drawn"].get<int>(), 20000) << "the canvas shows the cloud";
  ASSERT_TRUE(r["distance"].is_number()) << probe;
  const double d = r["distance"].get<double>();
  EXPECT_NEAR(d, 3.0, 0.05) << "the points under the two clicks";
  const double sigma_p = FloorPointSigma(FloorAndWall());
  EXPECT_NEAR(r["halfwidth95"].get<double>(), 1.96 * std::sqrt(std::pow(0.01 * d, 2) + 2 * sigma_p * sigma_p), 1e-4);
  char expected[64];
  std::snprintf(expected, sizeof expected, "%.3f m \xC2\xB1 %.3f m", d, r["halfwidth95"].get<double>());
  EXPECT_EQ(r["readout"].get<std::string>(), expected);
  EXPECT_NEAR(r["after_drag"].get<double>(), d, 1e-9) << "a drag orbits and measures nothing";
  EXPECT_TRUE(r["after_third"].is_null()) << "a third click starts a new measurement";
}
