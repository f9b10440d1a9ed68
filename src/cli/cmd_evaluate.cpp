// evaluate: scores a metric model (WS/metric, --model or --cloud) against a laser scan and/or
// reference camera poses; writes eval.json, distances.ply and report.html (src/eval, src/report).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/pipeline/evaluate_stage.hpp"

namespace fs = std::filesystem;

namespace metricsfm::cli {
namespace {

// EvalOptions plus the flags that need parsing.
struct EvaluateCommand {
  EvalOptions eval;
  std::string initial = "auto";
  std::vector<double> up;  // gravity up in the reference frame
};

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
  auto c = std::make_shared<EvaluateCommand>();
  EvalOptions& e = c->eval;
  cmd->add_option("--reference", e.reference, "Reference scan (PLY, PCD, XYZ, PTS, PTX, LAS)");
  cmd->add_option("--reference-poses", e.reference_poses,
                  "Reference cameras: COLMAP model, TUM trajectory, truth.json or Strecha camera folder");
  cmd->add_option("--model", e.model_dir, "COLMAP model in metres to score instead of WS/metric");
  cmd->add_option("--cloud", e.cloud, "Point cloud in metres to score instead of WS/metric/fused.ply");
  cmd->add_option("--out", e.out, "Output folder (default WS/eval)");
  cmd->add_option("--initial", c->initial, "Initial registration: auto, poses, features (FPFH + RANSAC) or identity")
      ->check(CLI::IsMember({"auto", "poses", "features", "identity"}))
      ->capture_default_str();
  cmd->add_option("--reference-unit", e.reference_unit_scale,
                  "Metres per reference unit (0: detect; 0.001 for millimetres; at most 1e6)")
      ->capture_default_str();
  cmd->add_option("--reference-up", c->up, "Up direction in the reference frame, three numbers (default 0 0 1)")
      ->expected(3);
  cmd->callback([c, &g] {
    EvalOptions e = c->eval;
    if (e.reference.empty() && e.reference_poses.empty())
      throw Error(ErrorKind::kUsage, "give --reference SCAN and/or --reference-poses FILE");
    if (g.workspace.empty() && e.model_dir.empty() && e.cloud.empty())
      throw Error(ErrorKind::kUsage, "give --workspace DIR, --model DIR or --cloud FILE");
    g.Check();
    e.initial = ParseInitialAlignment(c->initial);
    if (!c->up.empty()) {
      e.reference_up = Eigen::Vector3d(c->up[0], c->up[1], c->up[2]);
      if (!e.reference_up.allFinite() || !(e.reference_up.norm() > 0))
        throw Error(ErrorKind::kUsage, "--reference-up needs a finite, non-zero direction");
      e.reference_up.normalize();
    }
    e.threads = g.threads;
    e.Check();
    if (!e.reference.empty() && !fs::exists(e.reference)) ThrowBadInput(e.reference.string(), "", "no such reference file");
    if (!e.reference_poses.empty() && !fs::exists(e.reference_poses))
      ThrowBadInput(e.reference_poses.string(), "", "no such reference poses file or folder");
    // Scoring into the workspace writes it (WS/eval, report.json): hold its lease; with --out
    // elsewhere it is only read.
    std::optional<WorkspaceLease> lease;
    if (!g.workspace.empty() && e.out.empty()) lease.emplace(g.workspace);
    std::optional<Workspace> ws;
    if (!g.workspace.empty()) ws.emplace(g.workspace);
    const EvalResult r = RunEvaluate(e, ws ? &*ws : nullptr);
    PrintResult(r, r.out_dir);
  });
}

}  // namespace metricsfm::cli
