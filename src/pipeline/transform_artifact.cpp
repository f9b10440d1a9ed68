// WS/metric/transform.json (docs/scale.md): the similarity from the model's frame to metres, its
// uncertainty and the evidence behind it; or, when the scale is undetermined, the reason.
#include "metricsfm/error.hpp"
#include "metricsfm/internal/json.hpp"
#include "metricsfm/pipeline/artifacts.hpp"

namespace fs = std::filesystem;
using nlohmann::json;  // keys sorted, as the file has always been written

namespace metricsfm {
namespace {

json Rows(const Eigen::MatrixXd& m) { return json(json_util::MatrixToJson(m)); }

// Every candidate segment with its height at the metric scale: the assigned ones as evidence,
// the rest as background.
void EvidenceJson(const MetricResult& r, const AlignedScene& scene, json& evidence, json& background) {
  evidence = json::array();
  background = json::array();
  const double s = r.input_to_metric.scale;
  for (const auto& e : r.estimate.evidence) {
    const PlaneSegment* seg = nullptr;
    for (const auto& x : scene.segmentation.segments)
      if (x.id == e.segment) seg = &x;
    const double h_m = seg ? r.aligned_to_metric.Apply(seg->centroid).z() : e.height_model * s;
    json entry;
    if (e.weight > 0)
      entry = {{"segment", e.segment},          {"class", e.cls},
               {"height_model", e.height_model}, {"height_m", h_m},
               {"prior_mean_m", e.prior_mean_m}, {"prior_sigma_m", e.prior_sigma_m},
               {"weight", e.weight}};
    else
      entry = {{"segment", e.segment}, {"height_model", e.height_model}, {"height_m", h_m}};
    if (seg && seg->side_cover >= 0) entry["side_cover"] = seg->side_cover;
    (e.weight > 0 ? evidence : background).push_back(entry);
  }
}

}  // namespace

void WriteTransformJson(const fs::path& file, const MetricResult& r, const AlignedScene& scene,
                        const MetricOptions& opt) {
  const ScaleEstimate& est = r.estimate;
  json ev, background, alternatives = json::array();
  EvidenceJson(r, scene, ev, background);
  for (std::size_t i = 1; i < est.modes.size(); ++i)
    alternatives.push_back({{"scale", est.modes[i].scale}, {"posterior", est.modes[i].posterior},
                            {"explanation", est.modes[i].explanation}, {"meaning", est.modes[i].meaning}});
  json cues = json::array();
  for (const auto& c : est.cues)
    cues.push_back({{"cue", c.name}, {"value_model", c.value_model}, {"value_m", c.value_m},
                    {"prior_median_m", c.prior_median_m}, {"prior_log_sd", c.prior_log_sd},
                    {"contribution", c.contribution}});
  const Similarity& T = r.input_to_metric;
  const json j = {{"status", r.status},
                  {"scale", T.scale},
                  {"scale_sigma", r.scale_sigma},
                  {"scale_interval95", json::array({r.lo95, r.hi95})},
                  {"rotation", Rows(T.rotation)},
                  {"translation", json::array({T.translation.x(), T.translation.y(), T.translation.z()})},
                  {"matrix", Rows(T.Matrix())},
                  {"evidence", ev},
                  {"background", background},
                  {"cues", cues},
                  {"alternatives", alternatives},
                  {"posterior", est.modes.empty() ? 1.0 : est.modes[0].posterior},
                  {"explanation", est.modes.empty() ? "" : est.modes[0].explanation},
                  {"meaning", est.modes.empty() ? "" : est.modes[0].meaning},
                  {"estimator_scale", est.scale},
                  {"region", opt.priors.region},
                  {"priors", opt.priors.file.empty() ? "bundled" : opt.priors.file.string()},
                  {"refined", opt.refine},
                  {"floor_rms_m", r.refinement.floor_rms_m},
                  {"warnings", est.warnings}};
  json_util::WriteJsonFile(file, j, 1);
}

void WriteUndeterminedTransformJson(const fs::path& file, const std::string& reason,
                                    const Eigen::Matrix4d& input_to_aligned, const std::string& region) {
  const json j = {{"status", "undetermined"},
                  {"reason", reason},
                  {"region", region},
                  {"unscaled", "unscaled"},
                  {"aligned_matrix", Rows(input_to_aligned)}};
  json_util::WriteJsonFile(file, j, 1);
}

TransformRecord ReadTransformJson(const fs::path& file) {
  const auto j = json_util::ReadJsonFile(file);
  const std::string name = file.string();
  if (!j.is_object() || !j.contains("status") || !j["status"].is_string())
    ThrowBadInput(name, "", "expected an object with a \"status\"");
  TransformRecord t;
  t.status = j["status"].get<std::string>();
  t.region = j.value("region", "");
  if (t.status == "undetermined") {
    t.reason = j.value("reason", "");
    if (j.contains("aligned_matrix")) t.matrix = json_util::MatrixFromJson(j["aligned_matrix"], 4, 4, name, "aligned_matrix");
    return t;
  }
  if (!t.metric()) ThrowBadInput(name, "", "unknown status \"" + t.status + "\"");
  auto number = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_number()) ThrowBadInput(name, "", std::string("missing number \"") + key + "\"");
    return j[key].get<double>();
  };
  t.scale = number("scale");
  t.scale_sigma = number("scale_sigma");
  t.posterior = number("posterior");
  const auto& interval = j.contains("scale_interval95") ? j["scale_interval95"] : nlohmann::ordered_json();
  if (!interval.is_array() || interval.size() != 2 || !interval[0].is_number() || !interval[1].is_number())
    ThrowBadInput(name, "", "\"scale_interval95\" must be 2 numbers");
  t.lo95 = interval[0].get<double>();
  t.hi95 = interval[1].get<double>();
  t.matrix = json_util::MatrixFromJson(j.contains("matrix") ? j["matrix"] : nlohmann::ordered_json(), 4, 4, name, "matrix");
  t.explanation = j.value("explanation", "");
  if (j.contains("warnings") && j["warnings"].is_array())
    for (const auto& w : j["warnings"])
      if (w.is_string()) t.warnings.push_back(w.get<std::string>());
  return t;
}

}  // namespace metricsfm
