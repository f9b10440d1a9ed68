#include "metricsfm/pipeline/align_stage.hpp"

#include <cstdio>

#include "metricsfm/error.hpp"
#include "metricsfm/pipeline/artifacts.hpp"
#include "metricsfm/stopwatch.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

std::string ModelFingerprint(const fs::path& dir) {
  std::string s;
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin", "cameras.txt", "images.txt", "points3D.txt"})
    s += FileFingerprint(dir / f) + "|";
  return s;
}

// The model's images for the vertical edges: --images, else the workspace's own folder (when the
// model is the workspace's); a workspace whose folder is gone falls back to cameras and planes.
fs::path ImagesOf(const SourceOptions& o, const Workspace& ws) {
  if (!o.image_lines) return {};
  fs::path images = !o.images.empty() ? o.images : o.model.empty() ? ws.ImageFolder() : fs::path();
  if (images.empty() || fs::is_directory(images)) return images;
  if (!o.images.empty()) ThrowBadInput(o.images.string(), "", "no such image folder");
  std::fprintf(stderr, "metricsfm: warning: align: the workspace's image folder %s is gone: up from the cameras and planes only\n",
               images.c_str());
  return {};
}

}  // namespace

void SourceOptions::Check() const {
  if (!model.empty() && !cloud.empty()) throw Error(ErrorKind::kUsage, "--model and --cloud exclude each other");
  if (!cloud.empty() && !images.empty()) throw Error(ErrorKind::kUsage, "--images needs a model, not --cloud");
  if (!cloud.empty() && !fs::is_regular_file(cloud)) ThrowBadInput(cloud.string(), "", "no such point cloud file");
  if (!model.empty() && !fs::is_directory(model)) ThrowBadInput(model.string(), "", "no such model folder");
}

fs::path SourceWorkspace(const SourceOptions& o, const fs::path& workspace) {
  if (!workspace.empty()) return workspace;
  const fs::path in = !o.cloud.empty() ? o.cloud : o.model;
  return in.parent_path() / (in.filename().replace_extension().string() + "_metric");
}

SceneSource LoadSource(const SourceOptions& o, const Workspace& ws) {
  SceneSource src;
  if (!o.cloud.empty()) {
    src.cloud = ReadPointCloud(o.cloud);
    src.name = o.cloud.string();
    src.fingerprint = Fingerprint("cloud:" + fs::absolute(o.cloud).string() + "|" + FileFingerprint(o.cloud));
    return src;
  }
  const fs::path model_dir = !o.model.empty() ? o.model : ws.sparse_model();
  if (o.model.empty() && !HasModel(model_dir))
    ThrowBadInput(ws.root().string(), "", "holds no sparse model (sparse/0): run 'metricsfm reconstruct' first, or give --model/--cloud");
  src.model = ReadModel(model_dir);
  src.images = ImagesOf(o, ws);
  std::string fp = "model:" + ModelFingerprint(model_dir) + "|images:" + src.images.string();
  const fs::path fused = ws.fused_cloud();
  if (o.model.empty() && fs::is_regular_file(fused)) {
    src.cloud = ReadPly(fused);
    src.name = fused.string();
    fp += "|dense:" + FileFingerprint(fused);
  } else {
    src.cloud = CloudFromModel(*src.model);
    src.name = (model_dir / "points3D").string();
  }
  src.fingerprint = Fingerprint(fp);
  return src;
}

void AlignStageOptions::Check() const {
  source.Check();
  align.Check();
  segment.Check();
  CheckThreads("--threads", threads);
}

AlignSummary RunAlign(const AlignStageOptions& opt, Workspace& ws) {
  opt.Check();
  const Stopwatch clock;
  AlignOptions align_options = opt.align;
  SegmentOptions segment_options = opt.segment;
  align_options.threads = opt.threads;
  segment_options.threads = opt.threads;
  const SceneSource src = LoadSource(opt.source, ws);
  align_options.images = src.images;
  OptionList options;
  options.Append("align", align_options.ToList()).Append("segment", segment_options.ToList());
  AlignSummary summary;
  summary.source = src.name;
  summary.fingerprint = Fingerprint(src.fingerprint + "|" + options.Text());
  if (!opt.force && ws.StageDone("align", summary.fingerprint)) {
    summary.scene = ReadAlignedScene(ws.aligned());
    summary.resumed = true;
    ws.RecordResumed("align");
  } else {
    ws.ClearStage("align");
    summary.scene = AlignAndSegment(src.cloud, src.model ? &*src.model : nullptr, align_options, segment_options, src.name);
    WriteAlignedScene(ws.aligned(), summary.scene);
  }
  for (const auto& s : summary.scene.segmentation.segments)
    summary.horizontal_segments += s.kind == SegmentClass::kHorizontal;
  summary.seconds = clock.Seconds();
  if (summary.resumed) return summary;
  const Alignment& a = summary.scene.alignment;
  std::vector<std::string> warnings;
  for (const auto& w : a.warnings) warnings.push_back("align: " + w);
  ws.RecordStage("align", {{"seconds", summary.seconds},
                           {"points", static_cast<double>(summary.scene.cloud.size())},
                           {"segments", static_cast<double>(summary.scene.segmentation.segments.size())},
                           {"horizontal_segments", static_cast<double>(summary.horizontal_segments)},
                           {"confidence", a.confidence},
                           {"floor_found", a.floor_found ? 1.0 : 0.0}},
                 options, warnings);
  ws.MarkStageDone("align", summary.fingerprint);
  return summary;
}

}  // namespace metricsfm
