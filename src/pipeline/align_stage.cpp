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

SourceFiles FindSource(const SourceOptions& o, const Workspace& ws) {
  SourceFiles f;
  if (!o.cloud.empty()) {
    f.cloud = o.cloud;
    f.fingerprint = Fingerprint("cloud:" + fs::absolute(o.cloud).string() + "|" + FileFingerprint(o.cloud));
    return f;
  }
  f.model = !o.model.empty() ? o.model : ws.sparse_model();
  if (o.model.empty() && !HasModel(f.model))
    ThrowBadInput(ws.root().string(), "", "holds no sparse model (sparse/0): run 'metricsfm reconstruct' first, or give --model/--cloud");
  f.images = ImagesOf(o, ws);
  std::string fp = "model:" + ModelFingerprint(f.model) + "|images:" + f.images.string();
  if (o.model.empty() && fs::is_regular_file(ws.fused_cloud())) {
    f.cloud = ws.fused_cloud();
    fp += "|dense:" + FileFingerprint(f.cloud);
  }
  f.fingerprint = Fingerprint(fp);
  return f;
}

SceneSource LoadSource(const SourceFiles& f) {
  SceneSource src;
  src.images = f.images;
  src.fingerprint = f.fingerprint;
  if (!f.model.empty()) src.model = ReadModel(f.model);
  if (!f.cloud.empty()) {
    src.cloud = ReadPointCloud(f.cloud);
    src.name = f.cloud.string();
  } else {
    src.cloud = CloudFromModel(*src.model);
    src.name = (f.model / "points3D").string();
  }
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
  const SourceFiles files = FindSource(opt.source, ws);
  align_options.images = files.images;
  OptionList options;
  options.Append("align", align_options.ToList()).Append("segment", segment_options.ToList());
  AlignSummary summary;
  summary.fingerprint = Fingerprint(files.fingerprint + "|" + options.Text());
  if (!opt.force && ws.StageDone("align", summary.fingerprint)) {
    // The clouds are not read back: what resumes needs the alignment and the segments only.
    summary.scene.alignment = ReadAlignmentJson(ws.aligned() / "alignment.json");
    summary.scene.segmentation.segments = ReadSegmentsJson(ws.segments_json());
    summary.source = (files.cloud.empty() ? files.model : files.cloud).string();
    summary.resumed = true;
    ws.RecordResumed("align");
  } else {
    ws.ClearStage("align");
    const SceneSource src = LoadSource(files);
    summary.source = src.name;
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
