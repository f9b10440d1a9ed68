// Internal to the segment and align stages: the scale-free plane analysis both run. A cloud is
// reduced to voxels whose size is a multiple of its own point spacing, given PCL normals from k
// nearest neighbours, and cut into smooth regions by PCL region growing; each region gets a PCA
// plane. Nothing here uses an absolute length.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace metricsfm::planes {

struct AnalysisOptions {
  int k_neighbors = 20;
  double voxel_factor = 2.0;      // voxel edge = voxel_factor * point spacing
  double smoothness_deg = 4.0;
  double curvature = 0.05;
  int min_region_voxels = 30;
  int threads = 0;                // 0: all cores
};

// A region's plane from PCA of its voxel centres.
struct Region {
  std::vector<int> voxels;        // indices into Analysis::voxels
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // unit, eigenvector of the smallest eigenvalue
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // ascending
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();     // columns: eigenvectors, ascending
};

struct Analysis {
  std::size_t finite_points = 0;
  double spacing = 0;             // median nearest-neighbour distance of the input points
  double voxel = 0;               // voxel edge length
  std::vector<Eigen::Vector3f> voxels;          // voxel centroids
  std::vector<Eigen::Vector3f> voxel_normals;   // unit, or NaN where undefined
  std::vector<int> point_voxel;                 // per input point: voxel index, -1 when not finite
  std::vector<int> voxel_region;                // per voxel: region index, -1 when none
  std::vector<Region> regions;                  // largest first
  // Wall-clock seconds of each step (for the benchmark).
  double t_spacing = 0, t_voxels = 0, t_normals = 0, t_regions = 0;
};

// Indices of points with finite coordinates.
std::vector<int> FiniteIndices(const std::vector<Eigen::Vector3f>& points);

// Median nearest-neighbour distance over (a deterministic sample of) the finite points.
double PointSpacing(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& finite, int threads);

// The whole analysis. `where` names the input in errors. Throws kBadInput when fewer than
// k_neighbors + 1 finite points or when every point coincides.
Analysis Analyse(const std::vector<Eigen::Vector3f>& points, const AnalysisOptions& options, const std::string& where);

// PCA plane of a point set (fills normal, centroid, eigenvalues, axes of `region`).
void FitPlane(const std::vector<Eigen::Vector3d>& pts, Region& region);

// Area of the convex hull of 2D points (Andrew's monotone chain).
double ConvexHullArea(std::vector<Eigen::Vector2d> pts);

int ThreadCount(int requested);

}  // namespace metricsfm::planes
