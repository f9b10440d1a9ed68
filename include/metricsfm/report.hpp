// Self-contained HTML reports: inline CSS and SVG, no scripts, no network, so a page
// opens from disk anywhere. Built from the JSON files the stages write, so a report can be
// rebuilt at any time without rerunning anything.
#pragma once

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
struct RunReportInputs {
  std::string workspace;  // shown on the page
  std::string report_json, transform_json, segments_json, eval_json;
  std::string room_json;  // WS/metric/room.json: the room's measurements with their intervals
  std::string floor_plan_svg;  // WS/metric/floor_plan.svg, inlined under the room's table
};
std::string RenderRunReport(const RunReportInputs& inputs);

// A batch folder's page (DIR/summary.html): the counts by state, a table of every scene (state,
// scale with its sigma, evaluate's figures, the reason of a refusal or failure) and a plot of
// each evaluated scene's |scale error| against its sigma, with the 1.96 sigma line that an honest
// 95 % interval stays under. Refreshes itself every 30 s while scenes are queued or running.
std::string RenderBatchSummary(const std::vector<SceneStatus>& scenes, const std::string& generated);

}  // namespace metricsfm
