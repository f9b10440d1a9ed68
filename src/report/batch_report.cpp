// DIR/summary.html: every scene of a batch at a glance, and whether the sigmas were honest.
#include <cmath>
#include <map>

#include "html.hpp"
#include "metricsfm/report.hpp"

namespace metricsfm {
namespace {

const char* StateColour(SceneState s) {
  switch (s) {
    case SceneState::kDone: return "#dff0d8";
    case SceneState::kRunning: return "#d9e8fb";
    case SceneState::kRefused: return "#fff6d6";
    case SceneState::kFailed: return "#fde2e2";
    case SceneState::kQueued: break;
  }
  return "#f2f2f2";
}

std::string SceneTable(const std::vector<SceneStatus>& scenes) {
  using report::Escape;
  using report::Num;
  std::string t = "<table id='scenes'><tr><th>scene</th><th>status</th><th>exit</th><th>scale</th><th>sigma</th>"
                  "<th>scale error</th><th>gravity error</th><th>F1 at 5 cm</th><th>time</th><th>detail</th></tr>";
  for (const auto& s : scenes) {
    std::string detail = s.reason;
    if (s.state == SceneState::kFailed && !s.last_log_line.empty() && s.last_log_line != s.reason)
      detail += (detail.empty() ? "" : "<br>") + std::string("last log line: <code>") + Escape(s.last_log_line) + "</code>";
    else
      detail = Escape(detail);
    if (!s.job.empty()) detail += (detail.empty() ? "" : "<br>") + Escape(s.job + (s.host.empty() ? "" : " on " + s.host));
    t += "<tr class='scene' data-status='" + SceneStateName(s.state) + "' style='background:" + StateColour(s.state) + "'>";
    t += "<td>" + Escape(s.id) + "</td><td>" + SceneStateName(s.state) + "</td>";
    t += "<td class='num'>" + (s.exit_code >= 0 ? std::to_string(s.exit_code) : std::string("")) + "</td>";
    t += "<td class='num'>" + (std::isfinite(s.scale) ? Num(s.scale, "%.4f") : "") + "</td>";
    t += "<td class='num'>" + (std::isfinite(s.scale_sigma) ? Num(s.scale_sigma / s.scale * 100, "%.2f") + " %" : "") + "</td>";
    t += "<td class='num'>" + (std::isfinite(s.scale_error_pct) ? Num(s.scale_error_pct, "%+.2f") + " %" : "") + "</td>";
    t += "<td class='num'>" + (std::isfinite(s.gravity_error_deg) ? Num(s.gravity_error_deg, "%.2f") + "&deg;" : "") + "</td>";
    t += "<td class='num'>" + (std::isfinite(s.f1_5cm) ? Num(s.f1_5cm, "%.3f") : "") + "</td>";
    t += "<td class='num'>" + (s.seconds > 0 ? Num(s.seconds, "%.0f") + " s" : "") + "</td>";
    t += "<td>" + detail + "</td></tr>";
  }
  return t + "</table>";
}

std::string CalibrationPlot(const std::vector<SceneStatus>& scenes) {
  std::vector<double> x, y;
  std::vector<std::string> labels;
  for (const auto& s : scenes) {
    if (!std::isfinite(s.scale_error_pct) || !std::isfinite(s.scale_sigma) || !(s.scale > 0)) continue;
    x.push_back(s.scale_sigma / s.scale * 100);
    y.push_back(std::fabs(s.scale_error_pct));
    labels.push_back(s.id);
  }
  if (x.empty()) return "<p class='note'>No scene has both a scale and a reference yet: the plot of scale error "
                        "against sigma appears when evaluated scenes are done.</p>";
  int over = 0;
  for (std::size_t i = 0; i < x.size(); ++i) over += y[i] > 1.96 * x[i];
  return "<p>Each evaluated scene's |scale error| against the sigma it claimed. An honest 95 % interval keeps about 19 "
         "scenes in 20 under the 1.96 sigma line; here " + std::to_string(x.size() - static_cast<std::size_t>(over)) + " of " +
         std::to_string(x.size()) + " are.</p>" +
         report::ScatterChart(x, y, labels, "sigma claimed (% of scale)", "|scale error| (%)",
                              {{1.0, "1 sigma"}, {1.96, "1.96 sigma"}});
}

}  // namespace

std::string RenderBatchSummary(const std::vector<SceneStatus>& scenes, const std::string& generated) {
  std::map<SceneState, int> counts;
  for (const auto& s : scenes) ++counts[s.state];
  const bool live = counts[SceneState::kQueued] + counts[SceneState::kRunning] > 0;
  std::string b = "<h1>metricsfm batch</h1><p>Generated " + report::Escape(generated) + " from the scenes' workspaces" +
                  (live ? " (the page reloads every 30 s while scenes are queued or running)" : "") + ".</p>";
  b += "<p id='counts'>";
  for (SceneState s : {SceneState::kDone, SceneState::kRefused, SceneState::kFailed, SceneState::kRunning, SceneState::kQueued})
    b += "<span style='background:" + std::string(StateColour(s)) + ";padding:2px 8px;margin-right:6px'>" + SceneStateName(s) +
         ": <b>" + std::to_string(counts[s]) + "</b></span>";
  b += "</p>" + SceneTable(scenes) + "<h2>Scale error against sigma</h2>" + CalibrationPlot(scenes);
  std::string page = report::Page("metricsfm batch summary", b);
  if (live) page.replace(page.find("<title>"), 0, "<meta http-equiv='refresh' content='30'>");
  return page;
}

}  // namespace metricsfm
