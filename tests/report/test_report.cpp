// HTML reports: the run page from a workspace's JSON files (with and without a scale), the
// evaluation page from a real Evaluate run, and both opened in headless Chromium.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "metricsfm/eval.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/pipeline/scale_stage.hpp"
#include "metricsfm/report.hpp"
#include "support/box_room.hpp"
#include "support/chromium.hpp"
#include "support/test_util.hpp"

namespace fs = std::filesystem;
using namespace metricsfm;
using metricsfm::test::Chromium;
using metricsfm::test::RenderInChromium;
using metricsfm::test::TempDir;

namespace {

void WriteText(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << s;
}

bool Contains(const std::string& page, const std::string& what) { return page.find(what) != std::string::npos; }

// The first reference that would load something from outside the page (src=, href= or url( with a
// scheme other than data:, or a protocol-relative //host), or "" when there is none. Namespace
// declarations (xmlns="http://www.w3.org/2000/svg") name a namespace and load nothing.
std::string ExternalResource(const std::string& page) {
  static const std::regex ref(R"re((?:\b(?:src|href)\s*=\s*["']?|url\(\s*["']?)\s*(//|[A-Za-z][A-Za-z0-9+.-]*:)[^"'\s)>]*)re",
                              std::regex::icase);
  for (auto it = std::sregex_iterator(page.begin(), page.end(), ref); it != std::sregex_iterator(); ++it) {
    const std::string scheme = (*it)[1].str();
    if (scheme != "data:" && scheme != "DATA:") return it->str();
  }
  return "";
}

TEST(ExternalResourceCheck, FindsLoadsAndAllowsNamespaces) {
  EXPECT_EQ(ExternalResource(R"t(<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">)t"), "");
  EXPECT_EQ(ExternalResource(R"t(<img src="data:image/png;base64,AAAA"> <a href="#top">)t"), "");
  EXPECT_NE(ExternalResource(R"t(<img src="https://example.com/a.png">)t"), "");
  EXPECT_NE(ExternalResource(R"t(<link rel="stylesheet" href='http://cdn.example/x.css'>)t"), "");
  EXPECT_NE(ExternalResource(R"t(<script src="//cdn.example/x.js"></script>)t"), "");
  EXPECT_NE(ExternalResource(R"t(<div style="background: url( https://example.com/b.png )">)t"), "");
  EXPECT_NE(ExternalResource(R"t(<use xlink:href="http://example.com/s.svg#a"/>)t"), "");
  EXPECT_NE(ExternalResource(R"t(<a href="file:///etc/passwd">)t"), "");
}

void MakeWorkspace(const fs::path& ws, bool with_transform, const std::string& status = "ok") {
  WriteText(ws / "report.json", R"({"stages": {"ingest": {"seconds": 1.5, "images": 30, "skipped": 2},
    "mapping": {"seconds": 42.25, "registered": 29, "points": 8123}}, "warnings": ["2 images skipped: corrupt JPEG"]})");
  WriteText(ws / "aligned" / "segments.json", R"({"segments": [
    {"id": 0, "class": "horizontal", "height": 0.0, "num_points": 9000, "is_floor": true, "is_ceiling": false},
    {"id": 3, "class": "horizontal", "height": 37.4, "num_points": 400, "is_floor": false, "is_ceiling": false},
    {"id": 5, "class": "horizontal", "height": 60.2, "num_points": 700, "is_floor": false, "is_ceiling": false},
    {"id": 7, "class": "vertical", "height": 100, "num_points": 700, "is_floor": false, "is_ceiling": false}]})");
  if (with_transform)
    WriteText(ws / "metric" / "transform.json", std::string(R"({"scale": 0.012345, "scale_sigma": 0.00012, "scale_interval95": [0.01211, 0.01258],
      "status": ")") + status + R"(", "region": "eu", "alternatives": [{"scale": 0.0197, "posterior": 0.07}],
      "evidence": [{"segment": 3, "class": "chair_seat", "height_model": 37.4, "height_m": 0.4617, "prior_mean_m": 0.46, "prior_sigma_m": 0.015, "weight": 0.4},
                   {"segment": 5, "class": "table_top", "height_model": 60.2, "height_m": 0.7432, "prior_mean_m": 0.74, "prior_sigma_m": 0.015, "weight": 0.6}]})");
}

// A closed box room, 5 x 4 x 2.6 m, sampled every 5 cm.
PointCloud BoxRoom() {
  PointCloud c = test::BoxRoomScan(Eigen::Vector3f(5, 4, 2.6f), 0.05f);
  // A table top at 0.74 m, so that the height histogram has a furniture peak.
  for (float u = 1; u <= 2.2f; u += 0.03f)
    for (float v = 1; v <= 1.8f; v += 0.03f) c.positions.emplace_back(u, v, 0.74f);
  return c;
}

void ExpectNotBlank(const fs::path& png) {
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty()) << png;
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  const double dark = static_cast<double>(cv::countNonZero(img < 200)) / static_cast<double>(img.total());
  EXPECT_GT(sd[0], 10.0) << png << ": the screenshot is nearly uniform";
  EXPECT_GT(dark, 0.01) << png << ": almost no drawn pixels";
  EXPECT_LT(dark, 0.9) << png;
}

fs::path EvalRun(const fs::path& dir) {
  Progress::SetEnabled(false);
  const PointCloud room = BoxRoom();
  PointCloud model = room;
  for (auto& p : model.positions) p *= 1.05f;  // the model is 5 % too large
  WritePly(room, dir / "scan.ply");
  WritePly(model, dir / "model.ply");
  EvalOptions o;
  o.cloud = dir / "model.ply";
  o.reference = dir / "scan.ply";
  o.initial = InitialAlignment::kIdentity;
  o.out = dir / "eval";
  o.threads = 2;
  const EvalResult r = Evaluate(o);
  EXPECT_NEAR(r.scale_error_pct, 5.0, 0.1);
  return o.out;
}

// WS/report.html as the pipeline writes it.
std::string RunReportPage(const fs::path& ws) { return ReadFileToString(RunReport(Workspace(ws))); }

}  // namespace

TEST(RunReport, StagesScaleHistogramWarnings) {
  TempDir tmp;
  MakeWorkspace(tmp.path(), true);
  const fs::path page_path = RunReport(Workspace(tmp.path()));
  EXPECT_EQ(page_path, tmp.path() / "report.html");
  const std::string page = ReadFileToString(page_path);
  for (const char* s : {"0.012345", "0.01211 - 0.01258", "ingest", "mapping", "42.2", "registered 29", "2 images skipped: corrupt JPEG",
                        "chair_seat", "table_top", "46.2", "74.3", "<svg", "0.0197"})
    EXPECT_TRUE(Contains(page, s)) << s;
  EXPECT_FALSE(Contains(page, "<script"));
  EXPECT_EQ(ExternalResource(page), "") << "the page must be self-contained";
}

TEST(RunReport, SaysWhenScaleIsMissingOrUndetermined) {
  TempDir tmp;
  MakeWorkspace(tmp / "a", false);
  EXPECT_TRUE(Contains(RunReportPage(tmp / "a"), "Scale not determined: WS/metric/transform.json is absent"));
  MakeWorkspace(tmp / "b", true, "undetermined");
  const std::string page = RunReportPage(tmp / "b");
  EXPECT_TRUE(Contains(page, "Scale undetermined (status: undetermined)"));
  EXPECT_FALSE(Contains(page, "id='scale-table'"));
  // An empty workspace still gives a page that says what is absent.
  fs::create_directories(tmp / "c");
  const std::string empty = RunReportPage(tmp / "c");
  EXPECT_TRUE(Contains(empty, "No stages recorded"));
  EXPECT_TRUE(Contains(empty, "segments.json is absent"));
}

TEST(RunReport, RoomFiguresWithTheirIntervalsOrWhatIsMissing) {
  RunReportInputs in;
  EXPECT_TRUE(Contains(RenderRunReport(in), "Not measured: WS/metric/room.json is absent"));
  in.room_json = R"J({"width": {"value": 4.384, "lo95": 4.166, "hi95": 4.603, "basis": "between two walls (segments 3 and 5)"},
                     "length": {"value": 5.2, "lo95": 5.01, "hi95": null, "basis": "at least: the floor's extent"},
                     "ceiling_height": {"value": null, "lo95": null, "hi95": null, "basis": "unknown: the ceiling was not seen"},
                     "floor_area": {"value": 22.058, "lo95": 19.864, "hi95": 24.252, "basis": "the rectangle <of> walls"},
                     "doors": [{"wall_segment": 4, "centre": [2.44, 1.37], "kind": "leaf",
                                "width": {"value": 1.0256, "lo95": 0.9607, "hi95": 1.0904, "basis": "the wall's plane on both sides"},
                                "height": {"value": 1.646, "lo95": 1.564, "hi95": null, "basis": "at least: seen to 1.65 m"}}]})J";
  const std::string page = RenderRunReport(in);
  for (const char* s : {"<table id='room'>", "4.38 m", "[4.17, 4.60]", "at least 5.01", "unknown", "the ceiling was not seen",
                        "22.06 m2", "[19.86, 24.25]", "the rectangle &lt;of&gt; walls", "<table id='doors'>", "segment 4",
                        "1.03 m [0.96, 1.09]", "at least 1.65 m"})
    EXPECT_TRUE(Contains(page, s)) << s;
  in.room_json = "{not json";
  EXPECT_TRUE(Contains(RenderRunReport(in), "room.json is not readable JSON"));
}

TEST(EvalReport, KeyFiguresFromEvalJson) {
  TempDir tmp;
  const fs::path out = EvalRun(tmp.path());
  const std::string page = ReadFileToString(out / "report.html");
  for (const char* s : {"<b id='scale-error'>+5.00 %</b>", "from cloud", "id='distances'", "id='scores'", "Cumulative accuracy",
                        "Distance histograms", "Heights of horizontal surfaces", "Per-stage timings", "<polyline"})
    EXPECT_TRUE(Contains(page, s)) << s;
  EXPECT_FALSE(Contains(page, "<script"));
  EXPECT_EQ(ExternalResource(page), "") << "the page must be self-contained";
  WriteText(tmp / "bad.json", "{\"format\": \"something else\"}");
  EXPECT_NE(metricsfm::test::ErrorMessage([&] { WriteEvalReport(tmp / "bad.json", tmp / "bad.html"); }).find("not a metricsfm eval.json"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(tmp / "bad.html"));
}

TEST(ReportsInChromium, ScreenshotsNotBlankAndFiguresInDom) {
  if (Chromium().empty()) GTEST_SKIP() << "chromium is not installed (Debian package 'chromium', tools/setup.sh): browser test skipped";
  TempDir tmp;
  MakeWorkspace(tmp / "ws", true);
  const fs::path run_page = RunReport(Workspace(tmp / "ws"));
  const fs::path eval_dir = EvalRun(tmp.path());
  std::string dom;
  ASSERT_TRUE(RenderInChromium(run_page, tmp / "run.png", dom)) << "chromium failed to render " << run_page;
  ExpectNotBlank(tmp / "run.png");
  EXPECT_TRUE(Contains(dom, "0.012345"));
  EXPECT_TRUE(Contains(dom, "2 images skipped: corrupt JPEG"));
  EXPECT_TRUE(Contains(dom, "<svg"));
  ASSERT_TRUE(RenderInChromium(eval_dir / "report.html", tmp / "eval.png", dom)) << "chromium failed to render the eval report";
  ExpectNotBlank(tmp / "eval.png");
  EXPECT_TRUE(Contains(dom, "+5.00 %"));
  EXPECT_TRUE(Contains(dom, "id=\"scores\""));
}
