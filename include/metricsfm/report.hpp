// Self-contained HTML reports: inline CSS, SVG and (for the run page's 3D view) script, no
// network, so a page opens from disk anywhere. Built from the files the stages write, so a
// report can be rebuilt at any time without rerunning anything.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "metricsfm/batch.hpp"

namespace metricsfm {

// The evaluation page from eval.json (as Evaluate writes it): summary table, distance
// statistics and F-scores, the model's height histogram with the fitted classes, furniture
// tops against the reference, distance histograms, cumulative accuracy / completeness curves,
// per-stage timings, warnings. Written atomically to `html`. Throws kBadInput naming eval.json
// when it is unreadable.
void WriteEvalReport(const std::filesystem::path& eval_json, const std::filesystem::path& html);
std::string RenderEvalReport(const std::string& eval_json_text, const std::string& source = "eval.json");

// The run page (WS/report.html) from the texts of WS/report.json (stages, timings, counts,
// warnings), WS/metric/transform.json (scale, 95 % interval, status, evidence),
// WS/aligned/segments.json (height histogram of horizontal surfaces with the classes chosen) and
// WS/eval/eval.json, WS/metric/room.json. Each may be empty (absent): the page says what is missing (e.g. "scale not
// determined"); an unreadable one is listed among the warnings.
// What a point of the 3D view is, for its colour by class.
enum class ViewClass : std::uint8_t { kUnsegmented, kFloor, kCeiling, kVertical, kHorizontal, kOther };

// The metric cloud for the run page's 3D view: metres, the metric frame (z up, floor at z = 0).
struct ViewCloud {
  std::vector<Eigen::Vector3f> positions;
  std::vector<std::array<std::uint8_t, 3>> colors;  // empty or one per point
  std::vector<ViewClass> classes;                   // empty or one per point
  std::size_t source_points = 0;  // the cloud's size before SubsampleViewCloud (0: positions.size())
  double scale_rel_sigma = 0;     // the scale's sigma over the scale: a distance's share of the error bar
  double point_sigma_m = 0;       // one point's position noise (0: FloorPointSigma of this cloud)
};

// At most `max_points` of the cloud, drawn evenly and reproducibly (same cloud, same points).
ViewCloud SubsampleViewCloud(const ViewCloud& cloud, std::size_t max_points);
// The floor points' robust spread about z = 0 (1.4826 MAD of z), the noise of one point of the
// cloud as measured on its flattest surface; 0 when fewer than 100 floor points.
double FloorPointSigma(const ViewCloud& cloud);

struct RunReportInputs {
  std::string workspace;  // shown on the page
  std::string report_json, transform_json, segments_json, eval_json;
  std::string room_json;  // WS/metric/room.json: the room's measurements with their intervals
  std::string floor_plan_svg;  // WS/metric/floor_plan.svg, inlined under the room's table
  // The interactive 3D view (orbit, a 1 m floor grid, colour by photo or class, click two points
  // for their distance with its 95 % error bar): drawn when `cloud` has points and `three_js`
  // holds three.js and its OrbitControls (Debian's libjs-three), inlined; otherwise the page
  // says why there is no view. Subsample the cloud first: every point is embedded (10 bytes).
  ViewCloud cloud;
  std::string three_js;
  std::string no_view_reason;  // shown when there is no view (e.g. "libjs-three is not installed")
};
std::string RenderRunReport(const RunReportInputs& inputs);

// A batch folder's page (DIR/summary.html): the counts by state, a table of every scene (state,
// scale with its sigma, evaluate's figures, the reason of a refusal or failure) and a plot of
// each evaluated scene's |scale error| against its sigma, with the 1.96 sigma line that an honest
// 95 % interval stays under. Refreshes itself every 30 s while scenes are queued or running.
std::string RenderBatchSummary(const std::vector<SceneStatus>& scenes, const std::string& generated);

}  // namespace metricsfm
