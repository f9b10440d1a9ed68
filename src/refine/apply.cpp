// The scale stage: estimate, refine, apply. Writes WS/metric/ (docs/scale.md); when the scale
// is undetermined, the aligned unscaled model goes to metric/unscaled/ and transform.json says why.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/refine.hpp"
#include "metricsfm/segment.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace metricsfm {
namespace {

constexpr double kZ95 = 1.959963984540054;

Similarity FromAlignment(const Alignment& a) {
  Similarity s;
  s.rotation = a.rotation;
  s.translation = Eigen::Vector3d(0, 0, -a.floor_offset);
  return s;
}

json Matrix3(const Eigen::Matrix3d& m) {
  json j = json::array();
  for (int r = 0; r < 3; ++r) j.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return j;
}
json Matrix4(const Eigen::Matrix4d& m) {
  json j = json::array();
  for (int r = 0; r < 4; ++r) j.push_back(json::array({m(r, 0), m(r, 1), m(r, 2), m(r, 3)}));
  return j;
}

void WriteJson(const fs::path& file, const json& j) {
  WriteFileAtomically(file, [&](std::ofstream& out) { out << j.dump(1) << "\n"; }, false);
}

// The model, fused cloud and segment cloud under `t` into `dir`.
void WriteScene(const ScaleInputs& in, const Similarity& input_to_out, const Similarity& aligned_to_out,
                const fs::path& dir) {
  fs::create_directories(dir);
  if (in.model) WriteModel(TransformModel(*in.model, input_to_out), dir, ModelFormat::kBinary);
  if (in.dense) WritePly(TransformCloud(*in.dense, input_to_out), dir / "fused.ply");
  else WritePly(TransformCloud(in.scene->cloud, aligned_to_out), dir / "fused.ply");
  WritePly(TransformCloud(SegmentsCloud(in.scene->cloud, in.scene->segmentation), aligned_to_out), dir / "segments.ply");
}

void RemoveMetricFiles(const fs::path& dir) {
  std::error_code ec;
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin", "fused.ply", "segments.ply"}) fs::remove(dir / f, ec);
}

std::vector<double> CameraHeights(const Reconstruction* model, const Alignment& a) {
  std::vector<double> h;
  if (!model) return h;
  for (const auto& [id, im] : model->images) h.push_back(a.Apply(im.ProjectionCenter()).z());
  return h;
}

}  // namespace

Reconstruction TransformModel(const Reconstruction& model, const Similarity& t) {
  Reconstruction out = model;
  const Eigen::Matrix3d Rt = t.rotation.transpose();
  for (auto& [id, p] : out.points3D) p.xyz = t.Apply(p.xyz);
  for (auto& [id, im] : out.images) {
    // x_cam' = s x_cam = R_i R^T (X' - t) + s t_i.
    const Eigen::Matrix3d Ri = im.RotationWorldToCamera() * Rt;
    im.tvec = t.scale * im.tvec - Ri * t.translation;
    im.qvec = RotationToQuaternion(Ri);
  }
  return out;
}

PointCloud TransformCloud(const PointCloud& cloud, const Similarity& t) {
  PointCloud out = cloud;
  const Eigen::Matrix3f R = t.rotation.cast<float>();
  for (auto& p : out.positions) p = t.Apply(p.cast<double>()).cast<float>();
  for (auto& n : out.normals) n = R * n;
  return out;
}

AlignedScene ReadAlignedScene(const fs::path& dir) {
  AlignedScene s;
  s.alignment = ReadAlignmentJson(dir / "alignment.json");
  s.segmentation.segments = ReadSegmentsJson(dir / "segments.json");
  s.segmentation.ceiling_height = ReadCeilingHeight(dir / "segments.json");
  s.segmentation.point_spacing = ReadPointSpacing(dir / "segments.json");
  s.cloud = ReadPly(dir / "cloud.ply");
  const PointCloud labelled = ReadPly(dir / "segments.ply");
  const ScalarField* f = labelled.FindField("segment");
  if (!f || labelled.size() != s.cloud.size())
    ThrowBadInput((dir / "segments.ply").string(), "", "needs a \"segment\" field with one value per point of cloud.ply");
  s.segmentation.labels.reserve(f->values.size());
  const int n = static_cast<int>(s.segmentation.segments.size());
  for (double v : f->values) {
    const int l = static_cast<int>(std::lround(v));
    if (l < -1 || l >= n) ThrowBadInput((dir / "segments.ply").string(), "", "segment label " + std::to_string(l) + " out of range");
    s.segmentation.labels.push_back(l);
  }
  return s;
}

MetricResult ScaleAndApply(const ScaleInputs& in, const MetricOptions& opt, const fs::path& metric_dir) {
  if (!in.scene) throw Error(ErrorKind::kInternal, "ScaleAndApply needs an aligned scene");
  const AlignedScene& scene = *in.scene;
  const Similarity input_to_aligned = FromAlignment(scene.alignment);
  Progress progress("scale", 4);

  ScaleContext ctx;
  ctx.floor_found = scene.alignment.floor_found;
  ctx.floor_share = scene.alignment.floor_share;
  ctx.ceiling_height = scene.segmentation.ceiling_height.value_or(0.0);
  ctx.camera_heights = CameraHeights(in.model, scene.alignment);

  MetricResult result;
  try {
    result.estimate = EstimateScale(scene.segmentation.segments, ctx, opt.priors, opt.scale);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kScaleUndetermined) throw;
    // Documented refusal: the aligned, unscaled model and the reason; no stale metric files.
    fs::create_directories(metric_dir);
    RemoveMetricFiles(metric_dir);
    WriteScene(in, input_to_aligned, Similarity{}, metric_dir / "unscaled");
    json j = {{"status", "undetermined"},
              {"reason", e.what()},
              {"region", opt.priors.region},
              {"unscaled", "unscaled"},
              {"aligned_matrix", Matrix4(input_to_aligned.Matrix())}};
    WriteJson(metric_dir / "transform.json", j);
    progress.Finish();
    throw;
  }
  progress.Advance();
  const ScaleEstimate& est = result.estimate;

  // Refinement inputs: the floor's points, every horizontal segment's normal, the assigned
  // segments' heights with the share the estimator gave them (so Ceres combines as it did).
  RefineInputs ri;
  ri.initial_scale = est.scale;
  const auto& segs = scene.segmentation.segments;
  std::vector<int> floor_ids;
  double floor_spread = 0;
  for (const auto& s : segs)
    if (s.is_floor) {
      floor_ids.push_back(s.id);
      floor_spread = std::max(floor_spread, s.height_spread);
    }
  std::size_t floor_total = 0;
  for (int l : scene.segmentation.labels)
    if (l >= 0 && l < static_cast<int>(segs.size()) && segs[l].is_floor) ++floor_total;
  const std::size_t stride = std::max<std::size_t>(1, floor_total / std::max(1, opt.max_floor_points));
  std::size_t k = 0;
  for (std::size_t i = 0; i < scene.segmentation.labels.size(); ++i) {
    const int l = scene.segmentation.labels[i];
    if (l < 0 || l >= static_cast<int>(segs.size()) || !segs[l].is_floor) continue;
    if (k++ % stride == 0) ri.floor_points.push_back(scene.cloud.positions[i].cast<double>());
  }
  ri.floor_sigma_m = std::max(0.003, floor_spread * est.scale);
  ri.fix_tilt = scene.alignment.vertical_lines > 0;
  std::map<int, const ScaleEvidence*> evidence;
  for (const auto& e : est.evidence)
    if (e.weight > 0) evidence[e.segment] = &e;
  for (const auto& s : segs) {
    if (s.kind != SegmentClass::kHorizontal || s.is_ceiling) continue;
    RefineSegment r;
    r.centroid = s.centroid;
    r.normal = s.normal;
    auto it = evidence.find(s.id);
    if (it != evidence.end()) {
      r.prior_mean = it->second->prior_mean_m;
      r.rel_sd = est.rel_sigma / std::sqrt(it->second->weight);
    }
    ri.segments.push_back(r);
  }
  if (in.model && opt.camera_height_mean > 0) {
    ri.camera_height_mean = opt.camera_height_mean;
    for (const auto& [id, im] : in.model->images) ri.camera_centres.push_back(scene.alignment.Apply(im.ProjectionCenter()));
  }
  Similarity aligned_to_metric;
  aligned_to_metric.scale = est.scale;
  double rel_sigma = est.rel_sigma;
  if (opt.refine) {
    result.refinement = RefineSimilarity(ri);
    aligned_to_metric = result.refinement.transform;
    if (result.refinement.rel_sigma > 0) rel_sigma = result.refinement.rel_sigma;
  }
  progress.Advance();

  result.status = "ok";
  result.input_to_metric = aligned_to_metric.After(input_to_aligned);
  const double s = result.input_to_metric.scale;
  result.scale_sigma = s * rel_sigma;
  result.lo95 = s * std::exp(-kZ95 * rel_sigma);
  result.hi95 = s * std::exp(kZ95 * rel_sigma);

  fs::create_directories(metric_dir);
  WriteScene(in, result.input_to_metric, aligned_to_metric, metric_dir);
  progress.Advance();
  std::error_code ec;
  fs::remove_all(metric_dir / "unscaled", ec);

  json ev = json::array(), background = json::array(), alternatives = json::array();
  for (const auto& e : est.evidence) {
    const PlaneSegment* seg = nullptr;
    for (const auto& x : segs)
      if (x.id == e.segment) seg = &x;
    const double h_m = seg ? aligned_to_metric.Apply(seg->centroid).z() : e.height_model * s;
    if (e.weight > 0)
      ev.push_back({{"segment", e.segment},
                    {"class", e.cls},
                    {"height_model", e.height_model},
                    {"height_m", h_m},
                    {"prior_mean_m", e.prior_mean_m},
                    {"prior_sigma_m", e.prior_sigma_m},
                    {"weight", e.weight}});
    else
      background.push_back({{"segment", e.segment}, {"height_model", e.height_model}, {"height_m", h_m}});
  }
  for (std::size_t i = 1; i < est.modes.size(); ++i)
    alternatives.push_back({{"scale", est.modes[i].scale}, {"posterior", est.modes[i].posterior},
                            {"explanation", est.modes[i].explanation}});
  const Similarity& T = result.input_to_metric;
  json j = {{"status", "ok"},
            {"scale", s},
            {"scale_sigma", result.scale_sigma},
            {"scale_interval95", json::array({result.lo95, result.hi95})},
            {"rotation", Matrix3(T.rotation)},
            {"translation", json::array({T.translation.x(), T.translation.y(), T.translation.z()})},
            {"matrix", Matrix4(T.Matrix())},
            {"evidence", ev},
            {"background", background},
            {"alternatives", alternatives},
            {"posterior", est.modes.empty() ? 1.0 : est.modes[0].posterior},
            {"explanation", est.modes.empty() ? "" : est.modes[0].explanation},
            {"estimator_scale", est.scale},
            {"region", opt.priors.region},
            {"priors", opt.priors.file.empty() ? "bundled" : opt.priors.file.string()},
            {"refined", opt.refine},
            {"floor_rms_m", result.refinement.floor_rms_m},
            {"warnings", est.warnings}};
  WriteJson(metric_dir / "transform.json", j);
  progress.Advance();
  progress.Finish();
  return result;
}

}  // namespace metricsfm
