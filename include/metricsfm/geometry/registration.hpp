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

// Rigid model -> reference by FPFH features and RANSAC on clouds downsampled at `voxel`.
// Throws kBadInput when no consistent alignment is found.
Eigen::Matrix4d AlignByFeatures(const PointCloud& model, const PointCloud& reference, double voxel,
                                int threads = 0);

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
