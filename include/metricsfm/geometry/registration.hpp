// Rigid registration of one cloud to another: voxel downsampling, normals, FPFH features with
// RANSAC for an initial motion, and point-to-plane ICP (rigid, or with one extra scale
// parameter about the model's centroid).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "metricsfm/io/point_cloud.hpp"

namespace metricsfm::geometry {

// Voxel-grid downsampling: one point per occupied voxel, the mean of its points (normals summed
// on one side, then normalised; colours averaged). voxel <= 0 returns the cloud as it is.
PointCloud Downsample(const PointCloud& cloud, double voxel);

// Normals by PCL from the neighbours within `radius` (zero where too few), on `threads` threads
// (0: all cores).
void EstimateNormals(PointCloud& cloud, double radius, int threads = 0);

// Gravity known on both sides (a metric model is z up; the reference's up is given): a motion
// that tilts one onto the other by more than max_tilt_deg is a false match of the features.
struct UpConstraint {
  Eigen::Vector3d model_up = Eigen::Vector3d::UnitZ(), reference_up = Eigen::Vector3d::UnitZ();
  double max_tilt_deg = 20;
};

// Rigid model -> reference by FPFH features and RANSAC on clouds downsampled at `voxel`. With
// `up`, RANSAC is rerun (up to 8 times, each from its own seed) until a motion keeps the up
// within the constraint; if none does, the first consistent motion found is returned as it is.
// Throws kBadInput when no consistent alignment is found.
Eigen::Matrix4d AlignByFeatures(const PointCloud& model, const PointCloud& reference, double voxel,
                                int threads = 0, const UpConstraint* up = nullptr);

struct IcpOptions {
  std::vector<double> radii_m;  // correspondence radii, coarse to fine
  int iterations_per_radius = 15;
  bool estimate_scale = false;  // 7 DoF: also a scale about the model's centroid
  int threads = 0;              // 0: all cores
};
struct IcpResult {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  // model -> reference (scale in the 3x3 if estimated)
  double scale = 1;
  double rms = 0;  // point-to-plane residual of the inliers at the last radius
  double inlier_fraction = 0;
};
// Point-to-plane ICP of `model` onto `reference` (which must have normals), from `initial`.
IcpResult RefineIcp(const std::vector<Eigen::Vector3f>& model, const PointCloud& reference,
                    const Eigen::Matrix4d& initial, const IcpOptions& options);

}  // namespace metricsfm::geometry
