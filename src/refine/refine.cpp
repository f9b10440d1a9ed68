// Ceres refinement of the aligned-to-metric similarity: one cost functor per residual kind,
// templated on the scalar (as in Ceres's examples), over log scale, tilt and z offset.
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "metricsfm/error.hpp"
#include "metricsfm/refine.hpp"

namespace metricsfm {
namespace {

// z of scale * R(tilt) * p + (0, 0, tz).
template <typename T>
T MetricZ(const T* log_scale, const T* tilt, const T* tz, const Eigen::Vector3d& p) {
  const T aa[3] = {tilt[0], tilt[1], T(0)};
  const T x[3] = {T(p.x()), T(p.y()), T(p.z())};
  T y[3];
  ceres::AngleAxisRotatePoint(aa, x, y);
  return ceres::exp(log_scale[0]) * y[2] + tz[0];
}

// A floor point lies at z = 0. Measured in model units (metric z / scale, over the floor's
// noise in model units): in metres, shrinking the scale would shrink the floor noise too and
// pull the scale down.
struct FloorPointCost {
  FloorPointCost(const Eigen::Vector3d& p, double sigma_model) : p_(p), inv_sigma_(1.0 / sigma_model) {}
  template <typename T>
  bool operator()(const T* log_scale, const T* tilt, const T* tz, T* residual) const {
    residual[0] = MetricZ(log_scale, tilt, tz, p_) / ceres::exp(log_scale[0]) * inv_sigma_;
    return true;
  }
  Eigen::Vector3d p_;
  double inv_sigma_;
};

// A horizontal segment's normal is parallel to z: its rotated x and y components vanish.
struct NormalCost {
  NormalCost(const Eigen::Vector3d& n, double sigma) : n_(n.normalized()), inv_sigma_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* tilt, T* residual) const {
    const T aa[3] = {tilt[0], tilt[1], T(0)};
    const T x[3] = {T(n_.x()), T(n_.y()), T(n_.z())};
    T y[3];
    ceres::AngleAxisRotatePoint(aa, x, y);
    residual[0] = y[0] * inv_sigma_;
    residual[1] = y[1] * inv_sigma_;
    return true;
  }
  Eigen::Vector3d n_;
  double inv_sigma_;
};

// A segment's (or a camera's) height matches its prior in log space: (log h - log mean) / sd.
struct HeightPriorCost {
  HeightPriorCost(const Eigen::Vector3d& c, double mean, double rel_sd) : c_(c), log_mean_(std::log(mean)), inv_sd_(1.0 / rel_sd) {}
  template <typename T>
  bool operator()(const T* log_scale, const T* tilt, const T* tz, T* residual) const {
    T h = MetricZ(log_scale, tilt, tz, c_);
    if (!(h > T(1e-6))) return false;  // below the floor: infeasible step
    residual[0] = (ceres::log(h) - T(log_mean_)) * inv_sd_;
    return true;
  }
  Eigen::Vector3d c_;
  double log_mean_, inv_sd_;
};

}  // namespace

RefineResult RefineSimilarity(const RefineInputs& in) {
  if (!(in.initial_scale > 0) || !std::isfinite(in.initial_scale))
    throw Error(ErrorKind::kInternal, "refinement needs a positive initial scale");
  double log_scale[1] = {std::log(in.initial_scale)};
  double tilt[2] = {0, 0};
  double tz[1] = {0};

  ceres::Problem problem;
  problem.AddParameterBlock(log_scale, 1);
  problem.AddParameterBlock(tilt, 2);
  problem.AddParameterBlock(tz, 1);
  int heights = 0;
  for (const auto& p : in.floor_points)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FloorPointCost, 1, 1, 2, 1>(new FloorPointCost(p, in.floor_sigma_m / in.initial_scale)),
                             new ceres::HuberLoss(2.0), log_scale, tilt, tz);
  for (const auto& s : in.segments) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<NormalCost, 2, 2>(new NormalCost(s.normal, in.normal_sigma_rad)),
                             new ceres::HuberLoss(2.0), tilt);
    if (s.prior_mean > 0 && s.rel_sd > 0) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<HeightPriorCost, 1, 1, 2, 1>(new HeightPriorCost(s.centroid, s.prior_mean, s.rel_sd)),
          new ceres::HuberLoss(2.0), log_scale, tilt, tz);
      ++heights;
    }
  }
  if (in.camera_height_mean > 0)
    for (const auto& c : in.camera_centres)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HeightPriorCost, 1, 1, 2, 1>(
                                   new HeightPriorCost(c, in.camera_height_mean,
                                                       in.camera_height_rel_sd * std::sqrt(static_cast<double>(in.camera_centres.size())))),
                               nullptr, log_scale, tilt, tz);
  if (heights == 0) throw Error(ErrorKind::kScaleUndetermined, "scale undetermined: no segment has a furniture prior to refine against");
  if (in.floor_points.empty()) problem.SetParameterBlockConstant(tz);
  if (in.fix_tilt) problem.SetParameterBlockConstant(tilt);

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 50;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (std::getenv("METRICSFM_DEBUG_REFINE")) std::fprintf(stderr, "%s\n", summary.FullReport().c_str());

  RefineResult r;
  r.iterations = static_cast<int>(summary.iterations.size());
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  const double aa[3] = {tilt[0], tilt[1], 0};
  double R[9];
  ceres::AngleAxisToRotationMatrix(aa, R);  // column major
  r.transform.scale = std::exp(log_scale[0]);
  r.transform.rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::ColMajor>>(R);
  r.transform.translation = Eigen::Vector3d(0, 0, tz[0]);

  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = -1;
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> blocks = {{log_scale, log_scale}};
  if (covariance.Compute(blocks, &problem)) {
    double var = 0;
    covariance.GetCovarianceBlock(log_scale, log_scale, &var);
    if (var > 0 && std::isfinite(var)) r.rel_sigma = std::sqrt(var);
  }
  double sq = 0;
  for (const auto& p : in.floor_points) {
    const double z = r.transform.Apply(p).z();
    sq += z * z;
  }
  r.floor_rms_m = in.floor_points.empty() ? 0 : std::sqrt(sq / static_cast<double>(in.floor_points.size()));
  return r;
}

}  // namespace metricsfm
