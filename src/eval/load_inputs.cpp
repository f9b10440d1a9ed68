// Evaluate's loading: the model (a cloud and/or a COLMAP model), the reference scan in metres,
// the reference poses, and the scale stage's record beside the model.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "eval_internal.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/eval.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/stopwatch.hpp"
#include "scoring.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// The cloud from `cloud_file`, else the COLMAP model's points; the cameras from the COLMAP model.
void LoadModel(const EvalOptions& o, EvalInputs& in) {
  if (o.cloud.empty() && o.model_dir.empty())
    throw Error(ErrorKind::kUsage, "evaluate needs a model: --model DIR or --cloud FILE");
  if (!o.model_dir.empty() && !HasModel(o.model_dir))
    ThrowBadInput(o.model_dir.string(), "", "no COLMAP model here (cameras, images, points3D as .bin or .txt)");
  in.cloud_file = o.cloud;
  in.model_dir = o.model_dir;
  if (!in.model_dir.empty()) {
    const Reconstruction rec = ReadModel(in.model_dir);
    for (const auto& [id, im] : rec.images) {
      const auto renamed = o.image_names.find(im.name);
      const std::string& name = renamed == o.image_names.end() ? im.name : renamed->second;
      in.centres.emplace_back(name, im.ProjectionCenter());
      in.world_to_cam[name] = im.RotationWorldToCamera();
    }
    if (in.cloud_file.empty()) {
      for (const auto& [id, p] : rec.points3D) {
        in.cloud.positions.push_back(p.xyz.cast<float>());
        in.cloud.colors.push_back(p.rgb);
      }
    }
  }
  if (!in.cloud_file.empty()) in.cloud = ReadReferenceCloud(in.cloud_file);
}

// Refuses references whose size says they are not in metres, unless the unit was given.
double ReferenceUnitScale(const EvalOptions& o, const PointCloud& model, const PointCloud& reference, const fs::path& model_name) {
  if (o.reference_unit_scale > 0) return o.reference_unit_scale;
  if (model.size() < 10 || reference.size() < 10) return 1.0;
  const double dm = RobustDiagonal(model.positions), dr = RobustDiagonal(reference.positions);
  if (!(dm > 0) || !(dr > 0)) return 1.0;
  const double ratio = dr / dm;
  const std::string sizes = scoring::FormatFigures("its extent is %.4g units against the model's %.3g m (%.0fx)", dr, dm, ratio);
  if (ratio > 300 && ratio < 3000)
    ThrowBadInput(o.reference.string(), "", "looks like millimetres: " + sizes + "; convert it to metres or give its unit (--reference-unit 0.001)");
  if (ratio > 30 && ratio <= 300)
    ThrowBadInput(o.reference.string(), "", "looks like centimetres: " + sizes + "; convert it to metres or give its unit (--reference-unit 0.01)");
  if (ratio >= 3000 || ratio > 30)
    ThrowBadInput(o.reference.string(), "", "is not in the model's units: " + sizes);
  if (ratio < 1.0 / 30)
    ThrowBadInput(model_name.string(), "", scoring::FormatFigures("is %.0fx larger than the reference (%.3g against %.3g units): is the model metric?", 1 / ratio, dm, dr));
  return 1.0;
}

// The reference scan, turned into metres; the reference poses.
void LoadReferences(const EvalOptions& o, const fs::path& model_name, EvalInputs& in) {
  in.has_reference = !o.reference.empty();
  in.reference_file = o.reference;
  if (in.has_reference) {
    in.reference = ReadReferenceCloud(o.reference);
    in.reference_unit_scale = in.cloud.empty() ? (o.reference_unit_scale > 0 ? o.reference_unit_scale : 1.0)
                                               : ReferenceUnitScale(o, in.cloud, in.reference, model_name);
    if (in.reference_unit_scale != 1.0) {
      for (auto& p : in.reference.positions) p *= static_cast<float>(in.reference_unit_scale);
      in.warnings.push_back(scoring::FormatFigures("reference coordinates multiplied by %g to metres", in.reference_unit_scale));
    }
  }
  if (in.has_reference && in.cloud.empty())
    ThrowBadInput(model_name.string(), "", "the model has no points to compare with the reference scan");
  in.has_reference_poses = !o.reference_poses.empty();
  in.reference_poses_file = o.reference_poses;
  if (in.has_reference_poses) {
    in.reference_poses = ReadReferencePoses(o.reference_poses);
    if (in.centres.empty())
      ThrowBadInput(model_name.string(), "", "reference poses were given but the model has no cameras (give --model or a workspace)");
  }
}

// The text of a JSON file, "" when it is absent or (with a warning) not readable JSON.
std::string ReadJsonTextIfExists(const fs::path& p, std::vector<std::string>& warnings) {
  if (!fs::exists(p)) return "";
  try {
    std::string text = ReadFileToString(p);
    const auto parsed = nlohmann::ordered_json::parse(text);  // throws when it is not JSON
    (void)parsed;
    return text;
  } catch (const std::exception& e) {
    warnings.push_back(p.string() + ": not readable JSON, ignored");
    return "";
  }
}

}  // namespace

EvalInputs LoadEvalInputs(const EvalOptions& o, Progress* progress) {
  EvalInputs in;
  Stopwatch lap;
  LoadModel(o, in);
  in.step_seconds.emplace_back("load_model", lap.Seconds());
  const fs::path model_name = !in.cloud_file.empty() ? in.cloud_file : in.model_dir;
  if (in.cloud.empty() && in.centres.empty()) ThrowBadInput(model_name.string(), "", "the model has no points and no cameras");
  if (progress) progress->Advance();
  lap.Restart();
  LoadReferences(o, model_name, in);
  in.step_seconds.emplace_back("load_reference", lap.Seconds());
  if (progress) progress->Advance();
  return in;
}

EvalRecord ReadEvalRecord(const fs::path& transform_json, const fs::path& segments_json, const fs::path& report_json) {
  EvalRecord r;
  r.transform_json = ReadJsonTextIfExists(transform_json, r.warnings);
  r.segments_json = ReadJsonTextIfExists(segments_json, r.warnings);
  r.report_json = ReadJsonTextIfExists(report_json, r.warnings);
  return r;
}

}  // namespace metricsfm
