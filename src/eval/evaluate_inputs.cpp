// EvaluateInputs: from loaded inputs to the figures. The model is registered by a rigid motion
// only and scored as it is; the scale error is its own figure (docs/evaluation.md).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "eval_internal.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/eval.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/stopwatch.hpp"
#include "scoring.hpp"

namespace metricsfm {
namespace {

using scoring::FormatFigures;
using scoring::Transformed;

// Wall time of consecutive steps, appended to a result's step_seconds.
class StepClock {
 public:
  explicit StepClock(std::vector<std::pair<std::string, double>>& steps) : steps_(steps) {}
  void Done(const char* name) {
    steps_.emplace_back(name, lap_.Seconds());
    lap_.Restart();
  }

 private:
  std::vector<std::pair<std::string, double>>& steps_;
  Stopwatch lap_;
};

double AngleToUpDeg(const Eigen::Vector3d& up, const Eigen::Matrix3d& R) {
  return std::acos(std::clamp(up.dot(R * Eigen::Vector3d::UnitZ()), -1.0, 1.0)) * 180.0 / M_PI;
}

// Reference poses: the similarity of the camera centres measures the scale error, the camera
// orientations the gravity error. Returns whether enough poses matched for the fits.
bool FitReferencePoses(const EvalInputs& in, const EvalOptions& o, EvalResult& res) {
  const auto matches = MatchPoses(in.centres, in.reference_poses, o.max_timestamp_gap_s);
  res.matched_poses = matches.size();
  if (matches.size() < 3) {
    const std::string msg = "only " + std::to_string(matches.size()) + " of the model's " + std::to_string(in.centres.size()) +
                            " images match a reference pose (by name, file stem or timestamp); 3 are needed";
    if (o.initial == InitialAlignment::kPoses || !in.has_reference) ThrowBadInput(in.reference_poses_file.string(), "", msg);
    res.warnings.push_back(in.reference_poses_file.string() + ": " + msg);
    return false;
  }
  std::vector<Eigen::Vector3d> a, b;
  for (const auto& mt : matches) {
    a.push_back(mt.model);
    b.push_back(mt.reference);
  }
  const Similarity sim = FitSimilarity(a, b, true);
  const Similarity pose_rigid = FitSimilarity(a, b, false);
  res.pose_scale_error_pct = (1.0 / sim.scale - 1.0) * 100.0;
  res.similarity_model_to_reference = sim.Matrix();
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (sim.Apply(a[i]) - b[i]).squaredNorm();
  res.pose_rms_m = std::sqrt(sum / static_cast<double>(a.size()));
  res.scale_error_pct = res.pose_scale_error_pct;
  res.scale_error_source = "poses";
  res.model_to_reference = pose_rigid.Matrix();
  res.alignment = "poses";
  std::vector<Eigen::Matrix3d> model_r, reference_r;
  for (const auto& mt : matches) {
    model_r.push_back(in.world_to_cam.at(mt.name));
    reference_r.push_back(mt.reference_R_cam_to_world);
  }
  const OrientationFit of = FitOrientations(model_r, reference_r);
  res.gravity_error_orientations_deg = AngleToUpDeg(o.reference_up.normalized(), of.model_to_reference);
  res.orientation_rms_deg = of.rms_deg;
  return true;
}

InitialAlignment ChooseInitialAlignment(const EvalOptions& o, bool have_pose_fit) {
  InitialAlignment init = o.initial;
  if (init == InitialAlignment::kAuto) init = have_pose_fit ? InitialAlignment::kPoses : InitialAlignment::kFeatures;
  if (init == InitialAlignment::kPoses && !have_pose_fit)
    throw Error(ErrorKind::kUsage, "initial alignment 'poses' needs --reference-poses matching the model's images");
  return init;
}

// The initial rigid model -> reference of `init` (kPoses: already set by the pose fit).
void InitialRegistration(const EvalInputs& in, const EvalOptions& o, InitialAlignment init, double diag, EvalResult& res) {
  if (init == InitialAlignment::kTransform) {
    res.model_to_reference = *o.initial_transform;
    res.alignment = "transform";
  } else if (init == InitialAlignment::kIdentity) {
    res.model_to_reference = Eigen::Matrix4d::Identity();
    res.alignment = "identity";
  } else if (init == InitialAlignment::kFeatures) {
    // A model with the scale stage's record is our metric model: z up, as the reference's up is given.
    geometry::UpConstraint up;
    up.reference_up = o.reference_up;
    const bool metric_model = !in.record.transform_json.empty();
    res.model_to_reference =
        AlignByFeatures(in.cloud, in.reference, std::max(0.05, diag / 100), o.threads, metric_model ? &up : nullptr);
    res.alignment = "features";
  }
}

// The model downsampled for ICP: no more than a few ten thousand points spread evenly.
PointCloud IcpModel(const PointCloud& cloud, double voxel) {
  PointCloud model_ds = Downsample(cloud, voxel);
  if (model_ds.size() > 30000) {
    const std::size_t stride = (model_ds.size() + 29999) / 30000;
    std::vector<Eigen::Vector3f> kept;
    for (std::size_t i = 0; i < model_ds.size(); i += stride) kept.push_back(model_ds.positions[i]);
    model_ds.positions = std::move(kept);
    model_ds.normals.clear();
    model_ds.colors.clear();
  }
  return model_ds;
}

// Overlap: the share of model points near the reference once registered; refused below 10 %.
void CheckOverlap(const EvalInputs& in, const std::vector<float>& near, double voxel, EvalResult& res) {
  const double near_radius = std::max(10 * voxel, 0.1);
  const auto close = static_cast<double>(std::count_if(near.begin(), near.end(), [&](float d) { return d < near_radius; }));
  const double overlap = close / static_cast<double>(std::max<std::size_t>(1, near.size()));
  if (overlap < 0.1)
    ThrowBadInput(in.reference_file.string(), "",
                  FormatFigures("does not overlap the model: after registration only %.1f %% of the model lies within %.2f m of it", 100 * overlap, near_radius));
  if (overlap < 0.5) res.warnings.push_back(FormatFigures("only %.0f %% of the model lies within %.2f m of the reference", 100 * overlap, near_radius));
}

// Initial rigid alignment, then rigid point-to-plane ICP at shrinking radii; then a separate
// 7-DoF ICP from the rigid result for the scale the cloud would need, never applied to the
// scored model. Returns that similarity.
Eigen::Matrix4d RegisterClouds(const EvalInputs& in, const EvalOptions& o, InitialAlignment init, bool have_pose_fit,
                               EvalResult& res, StepClock& clock) {
  const double diag = RobustDiagonal(in.reference.positions);
  const double voxel = o.icp_voxel_m > 0 ? o.icp_voxel_m : std::max(0.01, diag / 300);
  InitialRegistration(in, o, init, diag, res);
  clock.Done("initial_alignment");
  const PointCloud model_ds = IcpModel(in.cloud, voxel);
  PointCloud ref_ds = Downsample(in.reference, voxel);
  ref_ds.normals.clear();
  EstimateNormals(ref_ds, 3 * voxel, o.threads);
  IcpOptions icp;
  icp.radii_m = {20 * voxel, 10 * voxel, 5 * voxel, 2.5 * voxel};
  icp.threads = o.threads;
  const IcpResult rigid = RefineIcp(model_ds.positions, ref_ds, res.model_to_reference, icp);
  clock.Done("rigid_icp");
  res.model_to_reference = rigid.transform;
  res.icp_rms_m = rigid.rms;
  CheckOverlap(in, NearestDistances(Transformed(model_ds.positions, rigid.transform), ref_ds.positions, o.threads), voxel, res);
  IcpOptions sim = icp;
  sim.estimate_scale = true;
  sim.radii_m = {10 * voxel, 5 * voxel, 2.5 * voxel};
  sim.iterations_per_radius = 20;
  const IcpResult scaled = RefineIcp(model_ds.positions, ref_ds, rigid.transform, sim);
  res.cloud_scale_error_pct = (1.0 / scaled.scale - 1.0) * 100.0;
  clock.Done("scale_icp");
  res.cloud_similarity_model_to_reference = scaled.transform;
  if (!have_pose_fit) {
    res.scale_error_pct = res.cloud_scale_error_pct;
    res.scale_error_source = "cloud";
    res.similarity_model_to_reference = scaled.transform;
  }
  return scaled.transform;
}

// Distances both ways, their scores and distributions, the floor offset and the furniture
// heights through S, and the model as scored (in the reference frame, a distance per point).
void ScoreClouds(const EvalInputs& in, const EvalOptions& o, const Eigen::Matrix4d& S, const Eigen::Vector3d& up,
                 EvalResult& res, StepClock& clock) {
  res.has_cloud = true;
  auto model_in_ref = Transformed(in.cloud.positions, res.model_to_reference);
  const auto d_mr = NearestDistances(model_in_ref, in.reference.positions, o.threads);
  const auto d_rm = NearestDistances(in.reference.positions, model_in_ref, o.threads);
  clock.Done("distances");
  res.scores = scoring::ThresholdScores(d_mr, d_rm, o.thresholds_m);
  scoring::DistancePlots(d_mr, d_rm, res.plots);
  res.dist_model_to_reference = Summarize(d_mr);
  res.dist_reference_to_model = Summarize(d_rm);
  const double ref_floor = scoring::FloorLevel(in.reference.positions, up);
  res.floor_offset_m = scoring::FloorOffset(in.reference, ref_floor, S, up);
  res.heights = scoring::CompareHeights(in.record.transform_json, in.record.segments_json, in.cloud, &in.reference, S,
                                        ref_floor, up);
  res.scored_model = in.cloud;
  res.scored_model.positions = std::move(model_in_ref);
  if (res.scored_model.has_normals()) {
    const Eigen::Matrix3f Rf = res.model_to_reference.block<3, 3>(0, 0).cast<float>();
    for (auto& n : res.scored_model.normals) n = Rf * n;
  }
  auto& field = res.scored_model.AddField("distance", PlyType::kFloat32);
  field.values.assign(d_mr.begin(), d_mr.end());
}

}  // namespace

EvalResult EvaluateInputs(const EvalInputs& in, const EvalOptions& o, Progress* progress) {
  if (!in.has_reference && !in.has_reference_poses)
    throw Error(ErrorKind::kUsage, "evaluate needs a reference: --reference SCAN and/or --reference-poses FILE");
  if (o.initial == InitialAlignment::kTransform && !o.initial_transform)
    throw Error(ErrorKind::kUsage, "initial alignment 'transform' needs the transform");
  const Stopwatch watch;
  EvalResult res;
  res.step_seconds = in.step_seconds;
  res.warnings = in.warnings;
  res.reference_unit_scale = in.reference_unit_scale;
  StepClock clock(res.step_seconds);
  const bool have_pose_fit = in.has_reference_poses && FitReferencePoses(in, o, res);
  if (progress) progress->Advance();

  const InitialAlignment init = ChooseInitialAlignment(o, have_pose_fit);
  Eigen::Matrix4d cloud_similarity = Eigen::Matrix4d::Identity();
  if (in.has_reference) {
    cloud_similarity = RegisterClouds(in, o, init, have_pose_fit, res, clock);
  } else if (init == InitialAlignment::kTransform) {
    res.model_to_reference = *o.initial_transform;
    res.alignment = "transform";
  }
  if (progress) progress->Advance();

  // Gravity through the scale-corrected registration when there are clouds (a rigid fit of a
  // mis-scaled room tilts a little to share out the error), else the rigid pose fit.
  const Eigen::Vector3d up = o.reference_up.normalized();
  const Eigen::Matrix3d R = res.model_to_reference.block<3, 3>(0, 0);
  const Eigen::Matrix3d Rg = in.has_reference ? Eigen::Matrix3d(cloud_similarity.block<3, 3>(0, 0) / cloud_similarity.block<3, 3>(0, 0).col(0).norm()) : R;
  res.gravity_error_deg = AngleToUpDeg(up, Rg);
  res.warnings.insert(res.warnings.end(), in.record.warnings.begin(), in.record.warnings.end());
  // Floor and furniture heights are compared through the scale-corrected registration.
  const Eigen::Matrix4d S = in.has_reference ? cloud_similarity : res.similarity_model_to_reference;
  if (in.has_reference)
    ScoreClouds(in, o, S, up, res, clock);
  else
    res.heights = scoring::CompareHeights(in.record.transform_json, in.record.segments_json, in.cloud, nullptr, S,
                                          std::numeric_limits<double>::quiet_NaN(), up);
  scoring::HeightPlot(in.cloud, in.record.transform_json, res.plots);
  if (progress) progress->Advance();
  res.seconds = watch.Seconds();
  return res;
}

}  // namespace metricsfm
