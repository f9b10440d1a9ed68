// The scale stage's controller: WS/aligned -> ComputeMetric -> WS/metric/.
#include "metricsfm/pipeline/scale_stage.hpp"

#include "metricsfm/error.hpp"
#include "metricsfm/geometry/transform.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/stopwatch.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// The model, the cloud and the segment cloud under `input_to_out` (model, dense cloud) and
// `aligned_to_out` (the aligned clouds) into `dir`.
void WriteScene(const ScaleInputs& in, const Similarity& input_to_out, const Similarity& aligned_to_out,
                const fs::path& dir) {
  fs::create_directories(dir);
  if (in.model) WriteModel(TransformModel(*in.model, input_to_out), dir, ModelFormat::kBinary);
  const PointCloud cloud = in.dense ? TransformCloud(*in.dense, input_to_out) : TransformCloud(in.scene->cloud, aligned_to_out);
  WritePly(cloud, dir / "fused.ply");
  if (!cloud.empty()) WriteLas(cloud, dir / "fused.las");  // the same cloud for CloudCompare and BIM tools
  WritePly(TransformCloud(SegmentsCloud(in.scene->cloud, in.scene->segmentation), aligned_to_out), dir / "segments.ply");
}

void RemoveMetricFiles(const fs::path& dir) {
  std::error_code ec;
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin", "fused.ply", "fused.las", "segments.ply"}) fs::remove(dir / f, ec);
}

[[noreturn]] void Refuse(const std::string& reason) { throw Error(ErrorKind::kScaleUndetermined, reason); }

// WS/metric/ was written for `fingerprint`: its transform.json, or the refusal it records.
ScaleSummary Resumed(Workspace& ws, const Stopwatch& clock) {
  ScaleSummary summary;
  summary.transform = ReadTransformJson(ws.transform());
  if (!summary.transform.metric()) {
    ws.RecordResumed("scale");
    Refuse(summary.transform.reason);
  }
  summary.warnings = summary.transform.warnings;
  summary.resumed = true;
  if (!fs::exists(ws.metric() / "fused.las") && fs::is_regular_file(ws.metric() / "fused.ply"))
    WriteLas(ReadPly(ws.metric() / "fused.ply"), ws.metric() / "fused.las");  // a workspace from before the LAS
  summary.seconds = clock.Seconds();
  summary.metric_dir = ws.metric();
  ws.RecordResumed("scale");
  return summary;
}

}  // namespace

void WriteScaleRefusal(const ScaleInputs& in, const MetricOptions& opt, const std::string& reason, const Workspace& ws) {
  const Similarity input_to_aligned = in.scene->alignment.AsSimilarity();
  fs::create_directories(ws.metric());
  RemoveMetricFiles(ws.metric());
  WriteScene(in, input_to_aligned, Similarity{}, ws.unscaled());
  WriteUndeterminedTransformJson(ws.transform(), reason, input_to_aligned.Matrix(), opt.priors.region);
}

void WriteMetricModel(const ScaleInputs& in, const MetricResult& r, const MetricOptions& opt, const Workspace& ws) {
  WriteScene(in, r.input_to_metric, r.aligned_to_metric, ws.metric());
  std::error_code ec;
  fs::remove_all(ws.unscaled(), ec);
  WriteTransformJson(ws.transform(), r, *in.scene, opt);
}

void ScaleStageOptions::Check() const {
  source.Check();
  metric.Check();
}

ScaleSummary RunScale(const ScaleStageOptions& opt, Workspace& ws) {
  opt.Check();
  const Stopwatch clock;
  const std::string align_fp = ws.StageFingerprint("align");
  if (align_fp.empty())
    ThrowBadInput(ws.aligned().string(), "", "no current alignment: run 'metricsfm align' (or scale) on this workspace");
  const SourceFiles files = FindSource(opt.source, ws);
  const OptionList options = opt.metric.ToList();
  const std::string fp = Fingerprint(align_fp + "|" + files.fingerprint + "|" + options.Text());
  if (!opt.force && ws.StageDone("scale", fp) && fs::exists(ws.transform())) return Resumed(ws, clock);
  ws.ClearStage("scale");
  const SceneSource src = LoadSource(files);

  const AlignedScene scene = ReadAlignedScene(ws.aligned());
  ScaleInputs in;
  in.scene = &scene;
  in.model = src.model ? &*src.model : nullptr;
  in.dense = &src.cloud;
  Progress progress("scale", 2);
  MetricResult r;
  try {
    r = ComputeMetric(in, opt.metric);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kScaleUndetermined) throw;
    WriteScaleRefusal(in, opt.metric, e.what(), ws);
    progress.Finish();
    ws.RecordStage("scale", {{"seconds", clock.Seconds()}, {"scale", 0.0}}, options,
                   {std::string("scale: ") + e.what()});
    ws.MarkStageDone("scale", fp);
    RunReport(ws);
    throw;
  }
  progress.Advance();
  WriteMetricModel(in, r, opt.metric, ws);
  progress.Advance();
  progress.Finish();

  ScaleSummary summary;
  summary.transform = ReadTransformJson(ws.transform());
  summary.warnings = r.estimate.warnings;
  summary.metric_dir = ws.metric();
  summary.seconds = clock.Seconds();
  std::vector<std::string> warnings;
  for (const auto& w : r.estimate.warnings) warnings.push_back("scale: " + w);
  ws.RecordStage("scale", {{"seconds", summary.seconds},
                           {"scale", r.input_to_metric.scale},
                           {"scale_sigma", r.scale_sigma},
                           {"lo95", r.lo95},
                           {"hi95", r.hi95}},
                 options, warnings);
  ws.MarkStageDone("scale", fp);
  RunReport(ws);
  return summary;
}

}  // namespace metricsfm
