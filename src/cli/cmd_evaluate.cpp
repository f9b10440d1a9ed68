// evaluate: scores a metric model (WS/metric, --model or --cloud) against a laser scan and/or
// reference camera poses; writes eval.json, distances.ply and report.html (src/eval, src/report).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/pipeline/evaluate_stage.hpp"

namespace fs = std::filesystem;

namespace metricsfm::cli {
namespace {

struct EvaluateCommandOptions {
  std::string reference, poses, model, cloud, out, initial = "auto";
  double unit = 0;
  std::vector<double> up;  // gravity up in the reference frame
};

InitialAlignment ParseInitial(const std::string& name) {
  if (name == "poses") return InitialAlignment::kPoses;
  if (name == "features") return InitialAlignment::kFeatures;
  if (name == "identity") return InitialAlignment::kIdentity;
  return InitialAlignment::kAuto;
}

void PrintResult(const EvalResult& r, const fs::path& out) {
  std::printf("evaluate: registered by %s", r.alignment.c_str());
  if (!std::isnan(r.scale_error_pct))
    std::printf("; scale error %+.2f %% (from %s)", r.scale_error_pct, r.scale_error_source.c_str());
  if (!std::isnan(r.gravity_error_deg)) std::printf("; gravity error %.2f deg", r.gravity_error_deg);
  if (!std::isnan(r.gravity_error_orientations_deg))
    std::printf(" (%.2f deg from the camera orientations)", r.gravity_error_orientations_deg);
  std::printf("\n");
  if (r.has_cloud) {
    std::printf("evaluate: model->reference median %.3f m, p95 %.3f m; reference->model median %.3f m, p95 %.3f m\n",
                r.dist_model_to_reference.median, r.dist_model_to_reference.p95, r.dist_reference_to_model.median,
                r.dist_reference_to_model.p95);
    for (const auto& s : r.scores)
      if (std::abs(s.threshold_m - 0.05) < 1e-9)
        std::printf("evaluate: at 5 cm accuracy %.1f %%, completeness %.1f %%, F1 %.1f %%\n", 100 * s.accuracy,
                    100 * s.completeness, 100 * s.f1);
  }
  for (const auto& w : r.warnings) std::printf("evaluate: warning: %s\n", w.c_str());
  std::printf("evaluate: %s, report %s\n", (out / "eval.json").c_str(), (out / "report.html").c_str());
}

}  // namespace

void AddEvaluate(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("evaluate", "Score a metric model against a laser scan or reference poses");
  auto o = std::make_shared<EvaluateCommandOptions>();
  cmd->add_option("--reference", o->reference, "Reference scan (PLY, PCD, XYZ, PTS, PTX, LAS)");
  cmd->add_option("--reference-poses", o->poses,
                  "Reference cameras: COLMAP model, TUM trajectory, truth.json or Strecha camera folder");
  cmd->add_option("--model", o->model, "COLMAP model in metres to score instead of WS/metric");
  cmd->add_option("--cloud", o->cloud, "Point cloud in metres to score instead of WS/metric/fused.ply");
  cmd->add_option("--out", o->out, "Output folder (default WS/eval)");
  cmd->add_option("--initial", o->initial, "Initial registration: auto, poses, features (FPFH + RANSAC) or identity")
      ->check(CLI::IsMember({"auto", "poses", "features", "identity"}))
      ->capture_default_str();
  cmd->add_option("--reference-unit", o->unit, "Metres per reference unit (0: detect; 0.001 for millimetres)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--reference-up", o->up, "Up direction in the reference frame, three numbers (default 0 0 1)")
      ->expected(3);
  cmd->callback([o, &g] {
    if (o->reference.empty() && o->poses.empty())
      throw Error(ErrorKind::kUsage, "give --reference SCAN and/or --reference-poses FILE");
    if (g.workspace.empty() && o->model.empty() && o->cloud.empty())
      throw Error(ErrorKind::kUsage, "give --workspace DIR, --model DIR or --cloud FILE");
    if (!o->reference.empty() && !fs::exists(o->reference)) ThrowBadInput(o->reference, "", "no such reference file");
    if (!o->poses.empty() && !fs::exists(o->poses)) ThrowBadInput(o->poses, "", "no such reference poses file or folder");
    EvalOptions e;
    e.workspace = g.workspace;
    e.model_dir = o->model;
    e.cloud = o->cloud;
    e.reference = o->reference;
    e.reference_poses = o->poses;
    e.out = o->out;
    e.initial = ParseInitial(o->initial);
    e.reference_unit_scale = o->unit;
    if (!o->up.empty()) {
      const Eigen::Vector3d up(o->up[0], o->up[1], o->up[2]);
      if (!(up.norm() > 0)) throw Error(ErrorKind::kUsage, "--reference-up needs a non-zero direction");
      e.reference_up = up.normalized();
    }
    e.threads = g.threads;
    const EvalResult r = RunEvaluate(e);
    PrintResult(r, r.out_dir);
  });
}

}  // namespace metricsfm::cli
