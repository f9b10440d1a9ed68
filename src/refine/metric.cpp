// The scale stage's computation: the furniture scale of an aligned scene, refined by Ceres into
// one similarity from the input frame to metres. Writing WS/metric/ is the pipeline's.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "metricsfm/error.hpp"
#include "metricsfm/geometry/transform.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/refine.hpp"
#include "metricsfm/segment.hpp"

namespace metricsfm {
namespace {

constexpr double kZ95 = 1.959963984540054;

std::vector<double> CameraHeights(const Reconstruction* model, const Alignment& a) {
  std::vector<double> h;
  if (!model) return h;
  for (const auto& [id, im] : model->images) h.push_back(a.Apply(im.ProjectionCenter()).z());
  return h;
}

// A subsample of the floor's points (at most options.max_floor_points), aligned frame.
std::vector<Eigen::Vector3d> FloorPoints(const AlignedScene& scene, int max_points) {
  const auto& segs = scene.segmentation.segments;
  std::size_t floor_total = 0;
  for (int l : scene.segmentation.labels)
    if (l >= 0 && l < static_cast<int>(segs.size()) && segs[l].is_floor) ++floor_total;
  const std::size_t stride = std::max<std::size_t>(1, floor_total / std::max(1, max_points));
  std::vector<Eigen::Vector3d> points;
  std::size_t k = 0;
  for (std::size_t i = 0; i < scene.segmentation.labels.size(); ++i) {
    const int l = scene.segmentation.labels[i];
    if (l < 0 || l >= static_cast<int>(segs.size()) || !segs[l].is_floor) continue;
    if (k++ % stride == 0) points.push_back(scene.cloud.positions[i].cast<double>());
  }
  return points;
}

// Refinement inputs: the floor's points, every horizontal segment's normal, the assigned
// segments' heights with the share the estimator gave them (so Ceres combines as it did).
RefineInputs RefinementInputs(const ScaleInputs& in, const MetricOptions& opt, const ScaleEstimate& est) {
  const AlignedScene& scene = *in.scene;
  RefineInputs ri;
  ri.initial_scale = est.scale;
  const auto& segs = scene.segmentation.segments;
  double floor_spread = 0;
  for (const auto& s : segs)
    if (s.is_floor) floor_spread = std::max(floor_spread, s.height_spread);
  ri.floor_points = FloorPoints(scene, opt.max_floor_points);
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
  return ri;
}

}  // namespace

MetricResult ComputeMetric(const ScaleInputs& in, const MetricOptions& opt) {
  if (!in.scene) throw Error(ErrorKind::kInternal, "ComputeMetric needs an aligned scene");
  const AlignedScene& scene = *in.scene;
  MetricResult result;
  result.input_to_aligned = scene.alignment.AsSimilarity();

  ScaleContext ctx;
  ctx.floor_found = scene.alignment.floor_found;
  ctx.floor_share = scene.alignment.floor_share;
  ctx.ceiling_height = scene.segmentation.ceiling_height.value_or(0.0);
  ctx.camera_heights = CameraHeights(in.model, scene.alignment);
  result.estimate = EstimateScale(scene.segmentation.segments, ctx, opt.priors, opt.scale);
  const ScaleEstimate& est = result.estimate;

  Similarity aligned_to_metric;
  aligned_to_metric.scale = est.scale;
  double rel_sigma = est.rel_sigma;
  if (opt.refine) {
    result.refinement = RefineSimilarity(RefinementInputs(in, opt, est));
    aligned_to_metric = result.refinement.transform;
    if (result.refinement.rel_sigma > 0) rel_sigma = result.refinement.rel_sigma;
  }
  result.status = est.status;
  result.aligned_to_metric = aligned_to_metric;
  result.input_to_metric = aligned_to_metric.After(result.input_to_aligned);
  const double s = result.input_to_metric.scale;
  result.scale_sigma = s * rel_sigma;
  result.lo95 = s * std::exp(-kZ95 * rel_sigma);
  result.hi95 = s * std::exp(kZ95 * rel_sigma);
  return result;
}

}  // namespace metricsfm

namespace metricsfm {

void MetricOptions::Check() const {
  if (priors.classes.empty()) throw Error(ErrorKind::kUsage, "the priors table has no furniture classes");
  scale.Check();
  CheckNonNegative("MetricOptions.camera_height_mean", camera_height_mean);
  CheckRange("MetricOptions.max_floor_points", max_floor_points, 10, 10000000);
}

OptionList MetricOptions::ToList() const {
  OptionList l;
  l.Add("priors.file", priors.file.empty() ? std::string("bundled") : priors.file.string());
  l.Add("priors.region", priors.region).Add("priors.background_weight", priors.background_weight);
  for (const auto& c : priors.classes) {
    std::vector<double> v = {c.mean, c.sd, c.lo, c.hi, c.mark_sd, c.min_length, c.min_width, c.max_length,
                             c.max_width, c.weight, c.enabled ? 1.0 : 0.0, static_cast<double>(c.surface),
                             c.tail_weight, c.tail_sd_factor};
    v.insert(v.end(), c.marks.begin(), c.marks.end());
    l.Add("priors." + c.name, v);
  }
  l.Append("scale", scale.ToList());
  l.Add("refine", refine).Add("camera_height_mean", camera_height_mean).Add("max_floor_points", max_floor_points);
  return l;
}

}  // namespace metricsfm
