// align and scale (the second half of run): the source (a workspace, any COLMAP model or a bare
// point cloud) through the align stage into WS/aligned, then the scale stage into WS/metric.
#include <cmath>
#include <cstdio>
#include <functional>
#include <filesystem>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/pipeline/measure_stage.hpp"

namespace fs = std::filesystem;

namespace metricsfm::cli {
namespace {

void PrintAlign(const AlignSummary& s, const Workspace& ws) {
  const Alignment& a = s.scene.alignment;
  char floor[96];
  std::snprintf(floor, sizeof floor, a.floor_found ? "found (%.1f %% of the cloud)"
                                                   : "not clear (lowest support used, %.1f %% of the cloud)",
                100 * a.floor_share);
  std::printf("align: up from %s (confidence %.2f), floor %s; %zu segments, %zu horizontal -> %s%s\n",
              a.up_source.c_str(), a.confidence, floor, s.scene.segmentation.segments.size(), s.horizontal_segments,
              ws.aligned().c_str(), s.resumed ? " (resumed)" : "");
}

void PrintScale(const ScaleSummary& s, const Workspace& ws) {
  for (const auto& w : s.warnings) std::fprintf(stderr, "metricsfm: warning: scale: %s\n", w.c_str());
  const TransformRecord& t = s.transform;
  const std::string ambiguous =
      t.status == "ambiguous" ? " AMBIGUOUS (posterior " + std::to_string(t.posterior).substr(0, 4) + ")" : "";
  std::printf("scale: %.6g m per model unit, sigma %.2f %%, 95 %% interval [%.6g, %.6g] (%s)%s -> %s%s\n", t.scale,
              100.0 * t.scale_sigma / t.scale, t.lo95, t.hi95, t.explanation.c_str(), ambiguous.c_str(),
              s.metric_dir.c_str(), s.resumed ? " (resumed)" : "");
  std::printf("report: %s\n", ws.report_html().c_str());
}

std::string Figure(const char* name, const Measurement& m, const char* unit) {
  if (!m.known()) return std::string(name) + " unknown";
  char buf[160];
  if (std::isfinite(m.hi95))
    std::snprintf(buf, sizeof buf, "%s %.2f %s [%.2f, %.2f]", name, m.value, unit, m.lo95, m.hi95);
  else
    std::snprintf(buf, sizeof buf, "%s at least %.2f %s", name, m.value, unit);
  return buf;
}

}  // namespace

void RunMeasureAndPrint(const MeasureStageOptions& options, Workspace& ws) {
  const MeasureSummary s = RunMeasure(options, ws);
  for (const auto& w : s.room.warnings) std::fprintf(stderr, "metricsfm: warning: measure: %s\n", w.c_str());
  std::printf("measure: %s, %s, %s, %s (95 %% intervals) -> %s%s\n", Figure("width", s.room.width, "m").c_str(),
              Figure("length", s.room.length, "m").c_str(), Figure("ceiling", s.room.ceiling_height, "m").c_str(),
              Figure("floor area", s.room.floor_area, "m2").c_str(), s.room_json.c_str(), s.resumed ? " (resumed)" : "");
}

void ScaleCommand::Resolve(const GlobalOptions& g) {
  WorkspaceRoot(g);  // the usage error first
  g.Check();
  if (!priors.empty() && !fs::is_regular_file(priors)) ThrowBadInput(priors, "", "no such priors file");
  scale.metric.priors = priors.empty() ? BundledPriors(region) : LoadPriors(priors, region);
  align.source = scale.source;
  align.threads = g.threads;
  align.force = force;
  scale.force = force;
  align.Check();
  scale.Check();
}

fs::path ScaleCommand::WorkspaceRoot(const GlobalOptions& g) const {
  if (scale.source.model.empty() && scale.source.cloud.empty() && g.workspace.empty())
    throw Error(ErrorKind::kUsage, "give --workspace DIR, --model DIR or --cloud FILE");
  return SourceWorkspace(scale.source, g.workspace);
}

void RunAlignAndScale(ScaleCommand& c, const GlobalOptions& g, bool scale) {
  Workspace ws(c.WorkspaceRoot(g));
  PrintAlign(RunAlign(c.align, ws), ws);
  if (!scale) return;
  try {
    PrintScale(RunScale(c.scale, ws), ws);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::kScaleUndetermined)
      std::printf("scale: undetermined; the aligned, unscaled model is in %s\n", ws.unscaled().c_str());
    throw;
  }
}

void AddAlignFlags(CLI::App* cmd, ScaleCommand& c) {
  cmd->add_flag("!--no-image-lines", c.scale.source.image_lines,
                "Up from the cameras and planes only, not the images' vertical edges");
}

void AddScaleFlags(CLI::App* cmd, ScaleCommand& c) {
  AddAlignFlags(cmd, c);
  cmd->add_option("--region", c.region, "Furniture standards region: US, EU, UK, Asia (default: the table's)");
  cmd->add_option("--priors", c.priors, "Furniture priors table (JSON, docs/scale.md) instead of the bundled one");
  cmd->add_flag("--accept-best", c.scale.metric.scale.accept_best,
                "When several scales fit about equally, write the best reading anyway, with status \"ambiguous\"");
  cmd->add_option("--max-surface-tilt", c.scale.metric.scale.max_surface_tilt_deg,
                  "Horizontal surfaces tilted more than this many degrees from level are no furniture height "
                  "(0: every one)")
      ->capture_default_str();
  cmd->add_flag("!--no-side-cover", c.scale.metric.scale.use_side_cover,
                "Read a table top or a chair seat from a top whether or not sides reach from it to the floor as a box's do");
}

namespace {

void AddSourceFlags(CLI::App* cmd, ScaleCommand& c) {
  auto* m = cmd->add_option("--model", c.scale.source.model, "COLMAP model folder (cameras, images, points3D)");
  auto* cl = cmd->add_option("--cloud", c.scale.source.cloud, "Point cloud (PLY, PCD, XYZ)");
  auto* i = cmd->add_option("--images", c.scale.source.images, "The model's image folder: up from the images' vertical edges");
  m->excludes(cl);
  i->excludes(cl);
  cmd->add_flag("--force", c.force, "Recompute even when WS/aligned and WS/metric are current");
}

}  // namespace

void AddScale(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("scale", "Metric scale of a workspace, a COLMAP model or a point cloud");
  auto c = std::make_shared<ScaleCommand>();
  AddSourceFlags(cmd, *c);
  AddScaleFlags(cmd, *c);
  cmd->callback([c, &g] {
    c->Resolve(g);
    const WorkspaceLease lease(c->WorkspaceRoot(g));
    RunAlignAndScale(*c, g, true);
  });
}

namespace {
// A command on an existing workspace: --workspace required, held under its lease for `body`.
void WithWorkspace(const GlobalOptions& g, const std::function<void(Workspace&)>& body) {
  if (g.workspace.empty()) throw Error(ErrorKind::kUsage, "give --workspace DIR");
  g.Check();
  if (!std::filesystem::is_directory(g.workspace))  // nothing to measure, and no empty folder left behind
    ThrowBadInput(g.workspace, "", "no such workspace: run 'metricsfm run' (or 'scale') into it first");
  const WorkspaceLease lease(g.workspace);
  Workspace ws(g.workspace);
  body(ws);
}
}  // namespace

void AddMeasure(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("measure", "Room width, length, ceiling height, floor area and walls with 95 % intervals "
                                            "(WS/metric/room.json)");
  auto o = std::make_shared<MeasureStageOptions>();
  cmd->add_flag("--force", o->force, "Recompute even when WS/metric/room.json is current");
  cmd->add_option("--min-wall-top", o->measure.min_wall_top_m, "Vertical segments whose top is lower are furniture (m)")
      ->capture_default_str();
  cmd->add_option("--min-wall-height", o->measure.min_wall_height_m, "Vertical segments spanning less height are furniture (m)")
      ->capture_default_str();
  cmd->callback([o, &g] {
    o->Check();
    WithWorkspace(g, [&](Workspace& ws) { RunMeasureAndPrint(*o, ws); });
  });
}

void AddMeshFlags(CLI::App* cmd, MeshOptions& o) {
  cmd->add_option("--mesh-depth", o.depth, "Poisson octree depth (finer surfaces need denser clouds)")->capture_default_str();
  cmd->add_option("--mesh-trim", o.trim, "Poisson trim: faces on thinner sample density are cut")->capture_default_str();
  cmd->add_option("--mesh-spacing", o.sample_spacing_m, "Poisson samples: one per voxel of this edge in metres (0: every point)")
      ->capture_default_str();
}

void RunMeshAndPrint(MeshOptions options, const GlobalOptions& g, Workspace& ws) {
  options.threads = g.threads;
  options.colmap = g.colmap;
  options.verbose = g.verbose;
  const MeshSummary m = RunMesh(options, ws);
  std::printf("mesh: %zu vertices, %zu faces; vertices to the cloud: median %.1f mm, p99 %.1f mm, %.2f %% beyond %.0f mm%s -> %s\n",
              m.vertices, m.faces, m.median_distance_m * 1000, m.p99_distance_m * 1000, m.far_fraction * 100,
              options.far_m * 1000, m.resumed ? " (resumed)" : "", m.mesh.c_str());
}

void AddMesh(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("mesh", "Surface mesh of the metric model (WS/metric/mesh.ply, COLMAP's Poisson mesher)");
  auto o = std::make_shared<MeshOptions>();
  cmd->add_flag("--force", o->force, "Recompute even when WS/metric/mesh.ply is current");
  AddMeshFlags(cmd, *o);
  cmd->callback([o, &g] {
    o->Check();
    WithWorkspace(g, [&](Workspace& ws) { RunMeshAndPrint(*o, g, ws); });
  });
}

void AddAlign(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand(
      "align", "Gravity, floor and plane segments of a workspace, a COLMAP model or a point cloud (WS/aligned)");
  auto c = std::make_shared<ScaleCommand>();
  AddSourceFlags(cmd, *c);
  AddAlignFlags(cmd, *c);
  cmd->callback([c, &g] {
    c->Resolve(g);
    const WorkspaceLease lease(c->WorkspaceRoot(g));
    RunAlignAndScale(*c, g, false);
  });
}

}  // namespace metricsfm::cli
