// The scale-free plane analysis that the align and segment stages both run. A cloud is reduced
// to voxels whose size is a multiple of its own point spacing, given normals from its k nearest
// voxels, and cut into smooth regions by region growing; each region gets a PCA plane. Nothing
// here uses an absolute length.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace metricsfm::geometry {

struct PlaneAnalysisOptions {
  int k_neighbors = 20;
  double voxel_factor = 2.0;      // voxel edge = voxel_factor * point spacing
  double smoothness_deg = 4.0;    // region growing: max angle between neighbouring normals
  double curvature = 0.05;        // region growing: max curvature of a seed
  int min_region_voxels = 30;     // smaller regions are dropped
  int threads = 0;                // 0: all cores
};

// The analysis options of a stage's options (AlignOptions, SegmentOptions), which name the shared
// fields alike. The voxel factor and the smallest region come from the caller: the stages name
// the latter differently, and the alignment runs the analysis at more than one voxel factor.
template <class StageOptions>
PlaneAnalysisOptions PlaneAnalysisOptionsOf(const StageOptions& stage, double voxel_factor, int min_region_voxels) {
  PlaneAnalysisOptions o;
  o.k_neighbors = stage.k_neighbors;
  o.voxel_factor = voxel_factor;
  o.smoothness_deg = stage.smoothness_deg;
  o.curvature = stage.curvature;
  o.min_region_voxels = min_region_voxels;
  o.threads = stage.threads;
  return o;
}

// A region's plane from PCA of its voxel centres.
struct PlaneRegion {
  std::vector<int> voxels;        // indices into PlaneAnalysis::voxels
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // unit, eigenvector of the smallest eigenvalue
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // ascending
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();     // columns: eigenvectors, ascending
};

struct PlaneAnalysis {
  std::size_t finite_points = 0;
  double spacing = 0;             // median nearest-neighbour distance of the input points
  double voxel = 0;               // voxel edge length
  std::vector<Eigen::Vector3f> voxels;          // voxel centroids
  std::vector<Eigen::Vector3f> voxel_normals;   // unit, or NaN where undefined
  std::vector<int> point_voxel;                 // per input point: voxel index, -1 when not finite
  std::vector<int> voxel_region;                // per voxel: region index, -1 when none
  std::vector<PlaneRegion> regions;             // largest first
  // Wall-clock seconds of each step (for the benchmark).
  double t_spacing = 0, t_voxels = 0, t_normals = 0, t_regions = 0;
};

// Indices of points with finite coordinates.
std::vector<int> FiniteIndices(const std::vector<Eigen::Vector3f>& points);

// Median nearest-neighbour distance over (a deterministic sample of) the finite points.
double PointSpacing(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& finite, int threads);

// The whole analysis. `where` names the input in errors. Throws kBadInput when fewer than
// k_neighbors + 1 finite points or when every point coincides.
PlaneAnalysis AnalysePlanes(const std::vector<Eigen::Vector3f>& points, const PlaneAnalysisOptions& options,
                            const std::string& where);

// PCA plane of a point set (fills normal, centroid, eigenvalues, axes of `region`).
void FitPlane(const std::vector<Eigen::Vector3d>& pts, PlaneRegion& region);

// Area of the convex hull of 2D points (Andrew's monotone chain).
double ConvexHullArea(std::vector<Eigen::Vector2d> pts);
// A simple polygon's signed area (shoelace: positive counter-clockwise) and the centroid of its
// area (the corners' mean when it has none).
double PolygonArea(const std::vector<Eigen::Vector2d>& polygon);
Eigen::Vector2d PolygonCentroid(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace metricsfm::geometry
