// Evaluate's writing: eval.json (its figures in the order of docs/evaluation.md), distances.ply
// and report.html.
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "metricsfm/eval.hpp"
#include "metricsfm/internal/json.hpp"
#include "metricsfm/report.hpp"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace metricsfm {
namespace {

ordered_json JsonNumber(double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(nullptr); }

ordered_json ParseOrNull(const std::string& text) { return text.empty() ? ordered_json(nullptr) : ordered_json::parse(text); }

ordered_json StatsJson(const DistanceStats& s) {
  return {{"count", s.count}, {"mean", s.mean}, {"median", s.median}, {"rms", s.rms}, {"p95", s.p95}, {"max", s.max}};
}

// Distances, scores and their distributions (clouds only).
void AddCloudFigures(const EvalResult& res, ordered_json& j) {
  const EvalPlots& p = res.plots;
  j["distances"] = {{"model_to_reference", StatsJson(res.dist_model_to_reference)},
                    {"reference_to_model", StatsJson(res.dist_reference_to_model)}};
  ordered_json scores = ordered_json::array();
  for (const auto& s : res.scores)
    scores.push_back({{"threshold_m", s.threshold_m}, {"accuracy", s.accuracy}, {"completeness", s.completeness}, {"f1", s.f1}});
  j["scores"] = scores;
  j["distance_histograms"] = {{"bin_m", p.distance_bin_m}, {"max_m", p.distance_max_m},
                              {"model_to_reference", p.histogram_model_to_reference},
                              {"reference_to_model", p.histogram_reference_to_model}};
  j["cumulative"] = {{"step_m", p.cumulative_step_m}, {"accuracy", p.cumulative_accuracy},
                     {"completeness", p.cumulative_completeness}};
}

// Furniture heights against the reference, the height histogram, and what the record says of
// the scale estimate and the run's stages.
void AddHeightFigures(const EvalInputs& in, const EvalResult& res, ordered_json& j) {
  ordered_json heights = ordered_json::array();
  for (const auto& h : res.heights)
    heights.push_back({{"segment", h.segment}, {"class", h.cls}, {"model_m", JsonNumber(h.model_m)}, {"reference_m", JsonNumber(h.reference_m)},
                       {"difference_m", JsonNumber(h.model_m - h.reference_m)}});
  j["heights"] = heights;
  ordered_json classes = ordered_json::array();
  for (const auto& c : res.plots.height_classes)
    classes.push_back({{"class", c.cls}, {"height_m", c.height_m}, {"prior_mean_m", c.prior_mean_m}});
  j["height_histogram"] = {{"bin_m", res.plots.height_bin_m}, {"counts", res.plots.height_counts}, {"classes", classes}};
  const ordered_json transform = ParseOrNull(in.record.transform_json);
  if (transform.is_object()) {
    ordered_json t;
    for (const char* k : {"scale", "scale_sigma", "scale_interval95", "status", "region"})
      if (transform.contains(k)) t[k] = transform[k];
    j["metric_transform"] = t;
  }
  const ordered_json report = ParseOrNull(in.record.report_json);
  if (report.is_object() && report.contains("stages")) j["stages"] = report["stages"];
}

ordered_json EvalJson(const EvalInputs& in, const EvalResult& res) {
  ordered_json j;
  j["format"] = "metricsfm-eval";
  j["version"] = 1;
  j["model"] = {{"cloud", in.cloud_file.string()}, {"colmap_model", in.model_dir.string()}, {"points", in.cloud.size()},
                {"images", in.centres.size()}};
  j["reference"] = {{"scan", in.reference_file.string()}, {"poses", in.reference_poses_file.string()},
                    {"points", in.reference.size()}, {"unit_scale", res.reference_unit_scale}};
  j["alignment"] = res.alignment;
  j["scale_error_pct"] = JsonNumber(res.scale_error_pct);
  j["scale_error_source"] = res.scale_error_source;
  j["pose_scale_error_pct"] = JsonNumber(res.pose_scale_error_pct);
  j["cloud_scale_error_pct"] = JsonNumber(res.cloud_scale_error_pct);
  j["matched_poses"] = res.matched_poses;
  j["pose_rms_m"] = JsonNumber(res.pose_rms_m);
  j["gravity_error_deg"] = JsonNumber(res.gravity_error_deg);
  j["gravity_error_orientations_deg"] = JsonNumber(res.gravity_error_orientations_deg);
  j["orientation_rms_deg"] = JsonNumber(res.orientation_rms_deg);
  j["floor_offset_m"] = JsonNumber(res.floor_offset_m);
  j["icp_rms_m"] = JsonNumber(res.icp_rms_m);
  j["model_to_reference"] = json_util::MatrixToJson(res.model_to_reference);
  j["similarity_model_to_reference"] = json_util::MatrixToJson(res.similarity_model_to_reference);
  if (res.has_cloud) {
    j["cloud_similarity_model_to_reference"] = json_util::MatrixToJson(res.cloud_similarity_model_to_reference);
    AddCloudFigures(res, j);
  }
  AddHeightFigures(in, res, j);
  j["warnings"] = res.warnings;
  ordered_json steps = ordered_json::object();
  for (const auto& [k, v] : res.step_seconds) steps[k] = v;
  j["step_seconds"] = steps;
  j["seconds"] = res.seconds;
  return j;
}

}  // namespace

void WriteEvalOutputs(const EvalInputs& in, const EvalResult& res, const fs::path& out, bool write_report) {
  fs::create_directories(out);
  if (res.has_cloud) WritePly(res.scored_model, out / "distances.ply");
  json_util::WriteJsonFile(out / "eval.json", EvalJson(in, res), 1);
  if (write_report) WriteEvalReport(out / "eval.json", out / "report.html");
}

fs::path DefaultEvalOutDir(const EvalInputs& in) {
  const fs::path base = !in.cloud_file.empty() ? in.cloud_file : in.model_dir;
  return base.parent_path() / (base.filename().string() + "_eval");
}

}  // namespace metricsfm
