// align, and scale (the second half of run): align + segment into WS/aligned, then the furniture
// scale, its Ceres refinement and the metric model in WS/metric, then WS/report.html. The input is
// a workspace (its dense cloud, else its sparse points, with its cameras), any COLMAP model, or a
// bare point cloud.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "commands.hpp"
#include "metricsfm/align.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io.hpp"
#include "metricsfm/refine.hpp"
#include "metricsfm/report.hpp"
#include "metricsfm/scale.hpp"
#include "metricsfm/segment.hpp"

namespace fs = std::filesystem;

namespace metricsfm::cli {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// What the scale stage reads: a cloud, and cameras when there are any.
struct ScaleSource {
  PointCloud cloud;
  std::optional<Reconstruction> model;
  std::string name;     // for messages
  fs::path images;      // the model's images, when known
};

ScaleSource LoadSource(const ScaleCommandOptions& o, const Workspace& ws) {
  ScaleSource src;
  if (!o.cloud.empty()) {
    src.cloud = ReadPointCloud(o.cloud);
    src.name = o.cloud;
    return src;
  }
  const fs::path model_dir = !o.model.empty() ? fs::path(o.model) : ws.sparse_model();
  if (o.model.empty() && !HasModel(model_dir))
    ThrowBadInput(ws.root().string(), "", "holds no sparse model (sparse/0): run 'metricsfm reconstruct' first, or give --model/--cloud");
  src.model = ReadModel(model_dir);
  if (o.image_lines) {
    src.images = !o.images.empty() ? fs::path(o.images) : o.model.empty() ? ws.ImageFolder() : fs::path();
    if (!src.images.empty() && !fs::is_directory(src.images)) {
      if (!o.images.empty()) ThrowBadInput(o.images, "", "no such image folder");
      std::fprintf(stderr, "metricsfm: warning: align: the workspace's image folder %s is gone: up from the cameras and planes only\n",
                   src.images.c_str());
      src.images.clear();
    }
  }
  const fs::path fused = ws.dense() / "fused.ply";
  if (o.model.empty() && fs::is_regular_file(fused)) {
    src.cloud = ReadPly(fused);
    src.name = fused.string();
  } else {
    src.cloud = CloudFromModel(*src.model);
    src.name = (model_dir / "points3D").string();
  }
  return src;
}

fs::path WorkspaceRoot(const ScaleCommandOptions& o, const GlobalOptions& g) {
  if (!g.workspace.empty()) return g.workspace;
  // --model DIR or --cloud FILE without a workspace: results beside the input.
  const fs::path in = !o.cloud.empty() ? fs::path(o.cloud) : fs::path(o.model);
  return in.parent_path() / (in.filename().replace_extension().string() + "_metric");
}

// align + segment of `src` into WS/aligned, recorded in report.json; prints a line.
AlignedScene RunAlignStage(const ScaleSource& src, const GlobalOptions& g, Workspace& ws) {
  auto t0 = std::chrono::steady_clock::now();
  AlignOptions align_options;
  align_options.threads = g.threads;
  align_options.images = src.images;
  SegmentOptions segment_options;
  segment_options.threads = g.threads;
  const AlignedScene scene =
      AlignAndSegment(src.cloud, src.model ? &*src.model : nullptr, align_options, segment_options, src.name);
  const fs::path aligned_dir = ws.root() / "aligned";
  WriteAlignedScene(aligned_dir, scene);
  std::size_t horizontal = 0;
  for (const auto& s : scene.segmentation.segments) horizontal += s.kind == SegmentClass::kHorizontal;
  ws.RecordStage("align", {{"seconds", SecondsSince(t0)},
                           {"points", static_cast<double>(scene.cloud.size())},
                           {"segments", static_cast<double>(scene.segmentation.segments.size())},
                           {"horizontal_segments", static_cast<double>(horizontal)},
                           {"confidence", scene.alignment.confidence},
                           {"floor_found", scene.alignment.floor_found ? 1.0 : 0.0}});
  for (const auto& w : scene.alignment.warnings) ws.AddWarning("align: " + w);
  char floor[96];
  std::snprintf(floor, sizeof floor, scene.alignment.floor_found ? "found (%.1f %% of the cloud)"
                                                                 : "not clear (lowest support used, %.1f %% of the cloud)",
                100 * scene.alignment.floor_share);
  std::printf("align: up from %s (confidence %.2f), floor %s; %zu segments, %zu horizontal -> %s\n",
              scene.alignment.up_source.c_str(), scene.alignment.confidence, floor, scene.segmentation.segments.size(),
              horizontal, aligned_dir.c_str());
  return scene;
}

void CheckSourceOptions(const ScaleCommandOptions& o, const GlobalOptions& g) {
  if (o.model.empty() && o.cloud.empty() && g.workspace.empty())
    throw Error(ErrorKind::kUsage, "give --workspace DIR, --model DIR or --cloud FILE");
  if (!o.cloud.empty() && !fs::is_regular_file(o.cloud)) ThrowBadInput(o.cloud, "", "no such point cloud file");
  if (!o.model.empty() && !fs::is_directory(o.model)) ThrowBadInput(o.model, "", "no such model folder");
}

void AddAlignOptions(CLI::App* cmd, ScaleCommandOptions& o) {
  cmd->add_flag("!--no-image-lines", o.image_lines, "Up from the cameras and planes only, not the images' vertical edges");
}

void AddSourceOptions(CLI::App* cmd, ScaleCommandOptions& o) {
  auto* m = cmd->add_option("--model", o.model, "COLMAP model folder (cameras, images, points3D)");
  auto* c = cmd->add_option("--cloud", o.cloud, "Point cloud (PLY, PCD, XYZ)");
  auto* i = cmd->add_option("--images", o.images, "The model's image folder: up from the images' vertical edges");
  m->excludes(c);
  i->excludes(c);
}

}  // namespace

void RunScaleStages(const ScaleCommandOptions& o, const GlobalOptions& g) {
  Workspace ws(WorkspaceRoot(o, g));
  const ScaleSource src = LoadSource(o, ws);
  const AlignedScene scene = RunAlignStage(src, g, ws);

  const auto t0 = std::chrono::steady_clock::now();
  MetricOptions metric;
  metric.priors = o.priors.empty() ? BundledPriors(o.region) : LoadPriors(o.priors, o.region);
  ScaleInputs inputs;
  inputs.scene = &scene;
  inputs.model = src.model ? &*src.model : nullptr;
  inputs.dense = &src.cloud;
  const fs::path metric_dir = ws.root() / "metric";
  try {
    const MetricResult r = ScaleAndApply(inputs, metric, metric_dir);
    ws.RecordStage("scale", {{"seconds", SecondsSince(t0)},
                             {"scale", r.input_to_metric.scale},
                             {"scale_sigma", r.scale_sigma},
                             {"lo95", r.lo95},
                             {"hi95", r.hi95}});
    for (const auto& w : r.estimate.warnings) {
      ws.AddWarning("scale: " + w);
      std::fprintf(stderr, "metricsfm: warning: scale: %s\n", w.c_str());
    }
    WriteRunReport(ws.root());
    std::printf("scale: %.6g m per model unit, sigma %.2f %%, 95 %% interval [%.6g, %.6g] (%s) -> %s\n",
                r.input_to_metric.scale, 100.0 * r.estimate.rel_sigma, r.lo95, r.hi95,
                r.estimate.modes.empty() ? "" : r.estimate.modes.front().explanation.c_str(), metric_dir.c_str());
    std::printf("report: %s\n", (ws.root() / "report.html").c_str());
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::kScaleUndetermined) {
      ws.RecordStage("scale", {{"seconds", SecondsSince(t0)}, {"scale", 0.0}});
      ws.AddWarning(std::string("scale: ") + e.what());
      WriteRunReport(ws.root());
      std::printf("scale: undetermined; the aligned, unscaled model is in %s\n", (metric_dir / "unscaled").c_str());
    }
    throw;
  }
}

void AddScaleOptions(CLI::App* cmd, ScaleCommandOptions& o) {
  AddAlignOptions(cmd, o);
  cmd->add_option("--region", o.region, "Furniture standards region: US, EU, UK, Asia (default: the table's)");
  cmd->add_option("--priors", o.priors, "Furniture priors table (JSON, docs/scale.md) instead of the bundled one");
}

void AddScale(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("scale", "Metric scale of a workspace, a COLMAP model or a point cloud");
  auto o = std::make_shared<ScaleCommandOptions>();
  AddSourceOptions(cmd, *o);
  AddScaleOptions(cmd, *o);
  cmd->callback([o, &g] {
    CheckSourceOptions(*o, g);
    if (!o->priors.empty() && !fs::is_regular_file(o->priors)) ThrowBadInput(o->priors, "", "no such priors file");
    RunScaleStages(*o, g);
  });
}

void AddAlign(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand(
      "align", "Gravity, floor and plane segments of a workspace, a COLMAP model or a point cloud (WS/aligned)");
  auto o = std::make_shared<ScaleCommandOptions>();
  AddSourceOptions(cmd, *o);
  AddAlignOptions(cmd, *o);
  cmd->callback([o, &g] {
    CheckSourceOptions(*o, g);
    Workspace ws(WorkspaceRoot(*o, g));
    RunAlignStage(LoadSource(*o, ws), g, ws);
  });
}

}  // namespace metricsfm::cli
