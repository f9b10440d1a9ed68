// The metric model: Ceres refinement of one similarity transform from the aligned frame to
// metres, and ComputeMetric, which estimates the furniture scale (metricsfm/scale.hpp) and
// refines it. The pipeline's scale stage (metricsfm/pipeline/scale_stage.hpp) writes WS/metric/.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "metricsfm/align.hpp"
#include "metricsfm/options.hpp"
#include "metricsfm/scale.hpp"
#include "metricsfm/similarity.hpp"

namespace metricsfm {

struct Reconstruction;
struct PointCloud;


// ---------------------------------------------------------------- refinement

struct RefineSegment {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // aligned frame, model units
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double prior_mean = 0;  // metres; 0: normal residual only (no height prior)
  double rel_sd = 0;      // sd of log height for this segment's residual
};

struct RefineInputs {
  std::vector<Eigen::Vector3d> floor_points;   // aligned frame (a few thousand at most)
  std::vector<RefineSegment> segments;
  std::vector<Eigen::Vector3d> camera_centres; // aligned frame; used when camera_height_mean > 0
  double camera_height_mean = 0;               // metres, 0 = no camera-height prior
  double camera_height_rel_sd = 0.2;
  double initial_scale = 1;                    // from the estimator
  double floor_sigma_m = 0.01;                 // floor points' noise (metres)
  double normal_sigma_rad = 0.02;
  // Keep the alignment's tilt: set when up was measured independently of the cloud (the images'
  // vertical edges), since the floor's thousands of points would otherwise outweigh it as if
  // their errors were independent, which in an MVS cloud they are not.
  bool fix_tilt = false;
};

struct RefineResult {
  Similarity transform;       // aligned frame -> metres; rotation a pure tilt (yaw kept), translation along z
  double rel_sigma = 0;       // sigma of log scale from ceres::Covariance (0 when it failed)
  int iterations = 0;
  bool converged = false;
  double floor_rms_m = 0;     // floor points' |z| RMS after refinement
};

// Residuals (one templated cost functor each): floor points at z = 0, horizontal segment normals
// parallel to z, segment heights against their priors (Huber loss), optionally camera heights.
// Parameters: log scale, tilt (rotation about x and y) and z offset: the horizontal position and
// heading are the alignment's, which nothing here observes.
RefineResult RefineSimilarity(const RefineInputs& inputs);

// ---------------------------------------------------------------- the stage

struct ScaleInputs {
  const AlignedScene* scene = nullptr;         // required: alignment, aligned cloud, segmentation
  const Reconstruction* model = nullptr;       // optional: the COLMAP model, input frame
  const PointCloud* dense = nullptr;           // optional: cloud for metric/fused.ply, input frame
                                               // (default: the aligned cloud)
};

struct MetricOptions {
  PriorTable priors = BundledPriors();
  ScaleOptions scale;
  bool refine = true;                          // Ceres refinement (off: the estimator's scale only)
  double camera_height_mean = 0;               // metres; > 0 adds a camera-height prior (hand-held: 1.45)
  int max_floor_points = 3000;

  void Check() const;         // kUsage naming the option
  OptionList ToList() const;  // the priors table's identity and every option
};

struct MetricResult {
  std::string status;                          // "ok" or "ambiguous" (ScaleEstimate::status)
  ScaleEstimate estimate;
  RefineResult refinement;
  Similarity input_to_aligned;                 // the alignment (rotation, floor to z = 0)
  Similarity aligned_to_metric;                // the refined similarity
  Similarity input_to_metric;                  // what transform.json's "matrix" holds
  double scale_sigma = 0;                      // absolute, metres per model unit
  double lo95 = 0, hi95 = 0;
};

// The furniture scale of `inputs.scene`, refined (options.refine) into one similarity from the
// input frame to metres. Throws kScaleUndetermined with the estimator's reason.
MetricResult ComputeMetric(const ScaleInputs& inputs, const MetricOptions& options);

}  // namespace metricsfm
