// The evaluation page, rendered from eval.json alone.
#include <cmath>
#include <nlohmann/json.hpp>

#include "html.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/report.hpp"

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;  // keeps the stages in pipeline order

namespace metricsfm {
namespace {

double Get(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::nan("");
  return j[key].get<double>();
}

std::vector<double> Vec(const json& j) {
  std::vector<double> v;
  if (j.is_array())
    for (const auto& x : j) v.push_back(x.is_number() ? x.get<double>() : 0.0);
  return v;
}

std::string StagesSection(const json& stages) {
  using namespace report;
  if (!stages.is_object() || stages.empty()) return "<p class='note'>No per-stage timings (no report.json in the workspace).</p>";
  std::string t = "<table id='stages'><tr><th>stage</th><th>seconds</th><th>figures</th></tr>";
  std::vector<std::string> labels;
  std::vector<double> secs;
  for (const auto& [name, fig] : stages.items()) {
    std::string figures;
    for (const auto& [k, v] : fig.items())
      if (k != "seconds" && v.is_number()) figures += Escape(k) + " " + Num(v.get<double>(), "%.4g") + "; ";
    const double s = Get(fig, "seconds");
    t += "<tr><td>" + Escape(name) + "</td><td class='num'>" + Num(s, "%.1f") + "</td><td>" + figures + "</td></tr>";
    labels.push_back(name);
    secs.push_back(std::isfinite(s) ? s : 0);
  }
  return t + "</table>" + HBarChart(labels, secs, "s");
}

}  // namespace

std::string RenderEvalReport(const std::string& text, const std::string& source) {
  using namespace report;
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    ThrowBadInput(source, "", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || j.value("format", "") != "metricsfm-eval") ThrowBadInput(source, "", "not a metricsfm eval.json");
  std::string b = "<h1>metricsfm evaluation</h1>";
  const json& model = j["model"];
  const json& ref = j["reference"];
  b += "<p>Model: <code>" + Escape(model.value("cloud", "") + " " + model.value("colmap_model", "")) + "</code><br>Reference: <code>" +
       Escape(ref.value("scan", "") + " " + ref.value("poses", "")) + "</code></p>";
  b += "<h2>Summary</h2>";
  const std::string src = j.value("scale_error_source", "");
  b += KeyValueTable({
           {"scale error", "<b id='scale-error'>" + Num(Get(j, "scale_error_pct"), "%+.2f") + " %</b> (" + Escape(src.empty() ? "not measured" : "from " + src) + ")"},
           {"scale error from camera poses", Num(Get(j, "pose_scale_error_pct"), "%+.2f") + " %"},
           {"scale error from the clouds (7-DoF ICP)", Num(Get(j, "cloud_scale_error_pct"), "%+.2f") + " %"},
           {"gravity error", "<span id='gravity-error'>" + Num(Get(j, "gravity_error_deg"), "%.2f") + "</span> deg"},
           {"floor offset (reference floor above model z = 0)", Num(Get(j, "floor_offset_m") * 100, "%+.1f") + " cm"},
           {"initial alignment", Escape(j.value("alignment", ""))},
           {"matched camera poses", Num(Get(j, "matched_poses"), "%.0f") + ", residual " + Num(Get(j, "pose_rms_m") * 100, "%.2f") + " cm rms"},
           {"ICP residual (point to plane)", Num(Get(j, "icp_rms_m") * 100, "%.2f") + " cm rms"},
           {"model points / reference points", Num(Get(model, "points"), "%.0f") + " / " + Num(Get(ref, "points"), "%.0f")},
           {"evaluation time", Num(Get(j, "seconds"), "%.1f") + " s"},
       },
       "summary");
  if (j.contains("metric_transform")) {
    const auto& t = j["metric_transform"];
    std::string interval = "n/a";
    if (t.contains("scale_interval95") && t["scale_interval95"].size() == 2)
      interval = Num(t["scale_interval95"][0].get<double>(), "%.4g") + " - " + Num(t["scale_interval95"][1].get<double>(), "%.4g");
    b += "<p>Metric scale the pipeline chose: " + Num(Get(t, "scale"), "%.5g") + " m per model unit (95 % interval " + interval +
         ", status " + Escape(t.value("status", "")) + ").</p>";
  }
  if (j.contains("distances")) {
    b += "<h2>Cloud-to-cloud distances (model registered rigidly, never rescaled)</h2>";
    b += "<table id='distances'><tr><th>direction</th><th>points</th><th>mean (cm)</th><th>median (cm)</th><th>RMS (cm)</th><th>95th pct (cm)</th></tr>";
    for (const char* dir : {"model_to_reference", "reference_to_model"}) {
      const auto& s = j["distances"][dir];
      b += std::string("<tr><td>") + (std::string(dir) == "model_to_reference" ? "model to reference (accuracy)" : "reference to model (completeness)") +
           "</td><td class='num'>" + Num(Get(s, "count"), "%.0f") + "</td><td class='num'>" + Num(Get(s, "mean") * 100, "%.2f") +
           "</td><td class='num'>" + Num(Get(s, "median") * 100, "%.2f") + "</td><td class='num'>" + Num(Get(s, "rms") * 100, "%.2f") +
           "</td><td class='num'>" + Num(Get(s, "p95") * 100, "%.2f") + "</td></tr>";
    }
    b += "</table>";
    b += "<table id='scores'><tr><th>threshold</th><th>accuracy</th><th>completeness</th><th>F1</th></tr>";
    for (const auto& s : j["scores"])
      b += "<tr><td>" + Num(Get(s, "threshold_m") * 100, "%g") + " cm</td><td class='num'>" + Num(Get(s, "accuracy") * 100, "%.1f") +
           " %</td><td class='num'>" + Num(Get(s, "completeness") * 100, "%.1f") + " %</td><td class='num'>" + Num(Get(s, "f1") * 100, "%.1f") + " %</td></tr>";
    b += "</table>";
    const auto& h = j["distance_histograms"];
    const double bin = Get(h, "bin_m");
    b += "<h2>Distance histograms</h2><p>Model to reference:</p>" +
         BarChart(Vec(h["model_to_reference"]), 0, bin * 100, "distance (cm)", "points");
    b += "<p>Reference to model:</p>" + BarChart(Vec(h["reference_to_model"]), 0, bin * 100, "distance (cm)", "points", {}, "#b5744a");
    const auto& c = j["cumulative"];
    Series acc{"accuracy", "#4a78b5", {}, Vec(c["accuracy"])}, comp{"completeness", "#b5744a", {}, Vec(c["completeness"])};
    const double step = Get(c, "step_m");
    for (std::size_t i = 0; i < acc.y.size(); ++i) acc.x.push_back(step * 100 * static_cast<double>(i + 1));
    for (std::size_t i = 0; i < comp.y.size(); ++i) comp.x.push_back(step * 100 * static_cast<double>(i + 1));
    for (auto& y : acc.y) y *= 100;
    for (auto& y : comp.y) y *= 100;
    b += "<h2>Cumulative accuracy and completeness</h2>" + LineChart({acc, comp}, "threshold (cm)", "share of points (%)", 100);
  } else {
    b += "<p class='note'>No reference scan: only the camera poses were compared.</p>";
  }
  b += "<h2>Heights of horizontal surfaces in the model</h2>";
  const auto& hh = j["height_histogram"];
  std::vector<Marker> marks;
  if (hh.contains("classes"))
    for (const auto& c : hh["classes"]) marks.push_back({Get(c, "height_m") * 100, c.value("class", "")});
  b += BarChart(Vec(hh["counts"]), 0, Get(hh, "bin_m") * 100, "height above the floor (cm)", "points", marks, "#7a5ab5");
  if (marks.empty()) b += "<p class='note'>No fitted furniture classes (no transform.json evidence).</p>";
  if (j.contains("heights") && !j["heights"].empty()) {
    b += "<h2>Furniture tops: model against reference</h2><table id='heights'><tr><th>segment</th><th>class</th><th>model (cm)</th><th>reference (cm)</th><th>difference (cm)</th></tr>";
    for (const auto& h : j["heights"])
      b += "<tr><td>" + Num(Get(h, "segment"), "%.0f") + "</td><td>" + Escape(h.value("class", "")) + "</td><td class='num'>" + Num(Get(h, "model_m") * 100, "%.1f") +
           "</td><td class='num'>" + Num(Get(h, "reference_m") * 100, "%.1f") + "</td><td class='num'>" + Num(Get(h, "difference_m") * 100, "%+.1f") + "</td></tr>";
    b += "</table>";
  }
  b += "<h2>Per-stage timings</h2>" + StagesSection(j.contains("stages") ? j["stages"] : json());
  if (j.contains("warnings") && !j["warnings"].empty()) {
    b += "<h2>Warnings</h2><ul>";
    for (const auto& w : j["warnings"]) b += "<li>" + Escape(w.get<std::string>()) + "</li>";
    b += "</ul>";
  }
  return Page("metricsfm evaluation", b);
}

void WriteEvalReport(const fs::path& eval_json, const fs::path& html) {
  const std::string page = RenderEvalReport(ReadFileToString(eval_json), eval_json.string());
  WriteFileAtomically(html, [&](std::ofstream& out) { out << page; }, false);
}

}  // namespace metricsfm
