// The run page WS/report.html, from the workspace's JSON files; each may be absent.
#include <cmath>
#include <nlohmann/json.hpp>

#include "cloud_view.hpp"
#include "html.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/report.hpp"

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;  // keeps the stages in pipeline order

namespace metricsfm {
namespace {

json ParseOptional(const std::string& text, const char* name, std::vector<std::string>& problems) {
  if (text.empty()) return nullptr;
  try {
    return json::parse(text);
  } catch (const std::exception& e) {
    problems.push_back(std::string(name) + " is not readable JSON: ignored");
    return nullptr;
  }
}

double Get(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::nan("");
  return j[key].get<double>();
}

// Scale first: it is what the run is for.
std::string ScaleSection(const json& tr) {
  using namespace report;
  std::string b;
  b += "<h2>Metric scale</h2>";
  const std::string status = tr.is_object() ? tr.value("status", "") : "";
  const double scale = Get(tr, "scale");
  if (!tr.is_object()) {
    b += "<p class='bad' id='scale'>Scale not determined: WS/metric/transform.json is absent (the scale stage did not run or failed).</p>";
  } else if (status == "undetermined" || !std::isfinite(scale) || scale <= 0) {
    b += "<p class='bad' id='scale'>Scale undetermined" + (status.empty() ? std::string() : " (status: " + Escape(status) + ")") +
         ": the furniture evidence did not fix the metric scale.</p>";
  } else {
    std::string interval = "n/a";
    if (tr.contains("scale_interval95") && tr["scale_interval95"].size() == 2)
      interval = Num(tr["scale_interval95"][0].get<double>(), "%.5g") + " - " + Num(tr["scale_interval95"][1].get<double>(), "%.5g");
    const double sig = Get(tr, "scale_sigma");
    b += KeyValueTable({{"scale (metres per model unit)", "<b id='scale'>" + Num(scale, "%.5g") + "</b>"},
                        {"sigma", Num(sig, "%.3g") + " (" + Num(sig / scale * 100, "%.2f") + " %)"},
                        {"95 % interval", interval},
                        {"status", Escape(status)},
                        {"priors region", Escape(tr.value("region", ""))}},
                       "scale-table");
    if (tr.contains("alternatives") && tr["alternatives"].is_array() && !tr["alternatives"].empty()) {
      b += "<table id='alternatives'><tr><th>alternative scale</th><th>posterior</th></tr>";
      for (const auto& a : tr["alternatives"])
        b += "<tr><td class='num'>" + Num(Get(a, "scale"), "%.5g") + "</td><td class='num'>" + Num(Get(a, "posterior"), "%.3f") + "</td></tr>";
      b += "</table>";
    }
  }

  return b;
}

// Height histogram of the horizontal segments, in metres when the scale is known.
std::string HeightsSection(const json& seg, const json& tr) {
  using namespace report;
  std::string b;
  const std::string status = tr.is_object() ? tr.value("status", "") : "";
  const double scale = Get(tr, "scale");
  b += "<h2>Heights of horizontal surfaces</h2>";
  const bool metric = std::isfinite(scale) && scale > 0 && status != "undetermined";
  if (seg.is_object() && seg.contains("segments")) {
    std::vector<double> heights, weights;
    for (const auto& s : seg["segments"]) {
      if (s.value("class", "") != "horizontal" || s.value("is_floor", false) || s.value("is_ceiling", false)) continue;
      const double h = Get(s, "height");
      if (!std::isfinite(h)) continue;
      heights.push_back(metric ? h * scale : h);
      const double n = Get(s, "num_points");
      weights.push_back(std::isfinite(n) ? n : 1.0);
    }
    double hmax = metric ? 2.5 : 0;
    if (!metric)
      for (double h : heights) hmax = std::max(hmax, 1.1 * h);
    if (hmax <= 0) hmax = 1;
    const double bin = metric ? 0.02 : hmax / 100;
    std::vector<double> counts(static_cast<std::size_t>(std::ceil(hmax / bin)), 0.0);
    for (std::size_t i = 0; i < heights.size(); ++i)
      if (heights[i] >= 0 && heights[i] < hmax) counts[std::min(counts.size() - 1, static_cast<std::size_t>(heights[i] / bin))] += weights[i];
    std::vector<Marker> marks;
    std::string table = "<table id='evidence'><tr><th>segment</th><th>class</th><th>height (cm)</th><th>prior (cm)</th><th>weight</th></tr>";
    if (tr.is_object() && tr.contains("evidence"))
      for (const auto& e : tr["evidence"]) {
        const std::string cls = e.value("class", "");
        if (e.value("weight", 0.0) > 0 && cls != "background") marks.push_back({metric ? Get(e, "height_m") * 100 : Get(e, "height_model"), cls});
        table += "<tr><td>" + Num(Get(e, "segment"), "%.0f") + "</td><td>" + Escape(cls) + "</td><td class='num'>" + Num(Get(e, "height_m") * 100, "%.1f") +
                 "</td><td class='num'>" + Num(Get(e, "prior_mean_m") * 100, "%.1f") + " +- " + Num(Get(e, "prior_sigma_m") * 100, "%.1f") +
                 "</td><td class='num'>" + Num(Get(e, "weight"), "%.3f") + "</td></tr>";
      }
    b += BarChart(counts, 0, metric ? bin * 100 : bin, metric ? "height above the floor (cm)" : "height above the floor (model units)",
                  "points in segments", marks, "#7a5ab5");
    if (!marks.empty()) b += table + "</table>";
    else b += "<p class='note'>No furniture classes were chosen.</p>";
  } else {
    b += "<p class='note'>No horizontal segments (WS/aligned/segments.json is absent).</p>";
  }

  return b;
}

std::string StagesSection(const json& rep) {
  using namespace report;
  std::string b;
  b += "<h2>Stages</h2>";
  if (rep.is_object() && rep.contains("stages") && rep["stages"].is_object() && !rep["stages"].empty()) {
    std::vector<std::string> labels;
    std::vector<double> secs;
    double total = 0;
    b += "<table id='stages'><tr><th>stage</th><th>seconds</th><th>counts</th></tr>";
    for (const auto& [name, fig] : rep["stages"].items()) {
      std::string counts;
      for (const auto& [k, v] : fig.items())
        if (k != "seconds" && v.is_number()) counts += Escape(k) + " " + Num(v.get<double>(), "%.6g") + "; ";
      const double s = Get(fig, "seconds");
      b += "<tr><td>" + Escape(name) + "</td><td class='num'>" + Num(s, "%.1f") + "</td><td>" + counts + "</td></tr>";
      labels.push_back(name);
      secs.push_back(std::isfinite(s) ? s : 0);
      total += std::isfinite(s) ? s : 0;
    }
    b += "<tr><th>total</th><td class='num'>" + Num(total, "%.1f") + "</td><td></td></tr></table>" + HBarChart(labels, secs, "s");
  } else {
    b += "<p class='note'>No stages recorded (WS/report.json is absent).</p>";
  }

  return b;
}

std::string WarningsSection(const json& rep, std::vector<std::string> warnings) {
  using namespace report;
  std::string b;
  if (rep.is_object() && rep.contains("warnings"))
    for (const auto& w : rep["warnings"])
      if (w.is_string()) warnings.push_back(w.get<std::string>());
  b += "<h2>Warnings</h2>";
  if (warnings.empty()) {
    b += "<p>None.</p>";
  } else {
    b += "<ul id='warnings'>";
    for (const auto& w : warnings) b += "<li>" + Escape(w) + "</li>";
    b += "</ul>";
  }
  return b;
}

// "0.92 m [0.87, 0.97]", "at least 1.65 m", or "unknown".
std::string FigureText(const json& f) {
  using report::Num;
  const double v = Get(f, "value"), lo = Get(f, "lo95"), hi = Get(f, "hi95");
  if (!std::isfinite(v)) return "unknown";
  return std::isfinite(hi) ? Num(v, "%.2f") + " m [" + Num(lo, "%.2f") + ", " + Num(hi, "%.2f") + "]" : "at least " + Num(v, "%.2f") + " m";
}

std::string DoorsTable(const json& room) {
  using report::Escape;
  if (!room.contains("doors") || !room["doors"].is_array()) return "";
  if (room["doors"].empty()) return "<p id='doors'>No doors found in the bounding walls.</p>";
  std::string b = "<table id='doors'><tr><th>door</th><th>in wall</th><th>kind</th><th>width (95 %)</th><th>height (95 %)</th><th>basis</th></tr>";
  int k = 0;
  for (const auto& d : room["doors"]) {
    const json w = d.value("width", json()), h = d.value("height", json());
    b += "<tr><td>" + std::to_string(++k) + "</td><td>segment " + std::to_string(d.value("wall_segment", -1)) + "</td><td>" +
         Escape(d.value("kind", "")) + "</td><td>" + FigureText(w) + "</td><td>" + FigureText(h) + "</td><td>" +
         Escape(w.is_object() ? w.value("basis", "") : "") + "; " + Escape(h.is_object() ? h.value("basis", "") : "") + "</td></tr>";
  }
  return b + "</table>";
}

// The room's figures as measure wrote them: value, 95 % interval (or "at least"), basis.
std::string RoomSection(const json& room) {
  using namespace report;
  std::string b = "<h2>Room</h2>";
  if (!room.is_object()) return b + "<p id='room'>Not measured: WS/metric/room.json is absent (run 'metricsfm measure').</p>";
  b += "<table id='room'><tr><th>figure</th><th>value</th><th>95 % interval</th><th>basis</th></tr>";
  const std::pair<const char*, const char*> rows[] = {
      {"width", "m"}, {"length", "m"}, {"ceiling_height", "m"}, {"floor_area", "m2"}};
  for (const auto& [key, unit] : rows) {
    const json f = room.contains(key) ? room[key] : json();
    const double v = Get(f, "value"), lo = Get(f, "lo95"), hi = Get(f, "hi95");
    const std::string value = std::isfinite(v) ? Num(v, "%.2f") + " " + unit : "unknown";
    const std::string interval = !std::isfinite(v) ? "" : std::isfinite(hi) ? "[" + Num(lo, "%.2f") + ", " + Num(hi, "%.2f") + "]"
                                                                              : "at least " + Num(lo, "%.2f");
    b += "<tr><td>" + std::string(key) + "</td><td>" + value + "</td><td>" + interval + "</td><td>" +
         Escape(f.is_object() ? f.value("basis", "") : "") + "</td></tr>";
  }
  return b + "</table>" + DoorsTable(room);
}

// The floor plan's SVG inlined (without its XML declaration) so that the page stays one file.
std::string FloorPlanSection(const std::string& svg) {
  if (svg.empty()) return "";
  const std::size_t start = svg.find("<svg");
  if (start == std::string::npos) return "";
  return "<h3>Floor plan</h3><div id='floor-plan'>" + svg.substr(start) +
         "</div><p>Also WS/metric/floor_plan.svg and floor_plan.dxf (metres).</p>";
}

}  // namespace

std::string RenderRunReport(const RunReportInputs& in) {
  using namespace report;
  std::vector<std::string> problems;
  const json rep = ParseOptional(in.report_json, "report.json", problems);
  const json tr = ParseOptional(in.transform_json, "transform.json", problems);
  const json seg = ParseOptional(in.segments_json, "segments.json", problems);
  const json ev = ParseOptional(in.eval_json, "eval.json", problems);
  const json room = ParseOptional(in.room_json, "room.json", problems);
  std::string b = "<h1>metricsfm run report</h1><p>Workspace: <code>" + Escape(in.workspace) + "</code></p>";
  b += ScaleSection(tr) + RoomSection(room) + FloorPlanSection(in.floor_plan_svg) +
       CloudViewSection(in.cloud, in.three_js, in.no_view_reason) + HeightsSection(seg, tr) + StagesSection(rep);
  if (ev.is_object()) {
    b += "<h2>Evaluation</h2><p>Scale error " + Num(Get(ev, "scale_error_pct"), "%+.2f") + " %, gravity error " + Num(Get(ev, "gravity_error_deg"), "%.2f") +
         " deg (details: <a href='eval/report.html'>eval/report.html</a>).</p>";
  }

  b += WarningsSection(rep, problems);
  return Page("metricsfm run report", b);
}


}  // namespace metricsfm
