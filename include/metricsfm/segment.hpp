// Plane segmentation of an aligned cloud (issue #5): planar segments with their heights above
// the floor, in model units. Shared with the scale estimator (issue #6).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace metricsfm {

enum class SegmentClass { kHorizontal, kVertical, kOther };

struct PlaneSegment {
  int id = 0;                       // label in the per-point label array
  SegmentClass kind = SegmentClass::kOther;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // aligned frame, unit; horizontal ones point up
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero(); // aligned frame (floor at z = 0)
  double height = 0.0;              // centroid height above the floor (model units)
  double height_spread = 0.0;       // standard deviation of the points' heights
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();   // lengths along the PCA axes, largest first
  double area = 0.0;                // convex hull area of the projected points (model units^2)
  std::size_t num_points = 0;
  bool is_floor = false;
  bool is_ceiling = false;
};

}  // namespace metricsfm

#include <filesystem>
#include <string>

namespace metricsfm {

struct PointCloud;
struct Alignment;

struct SegmentOptions {
  int k_neighbors = 20;             // normals and region growing neighbourhoods
  double smoothness_deg = 4.0;      // region growing: max angle between neighbouring normals
  double curvature = 0.05;          // region growing: max curvature of a seed
  int threads = 0;                  // 0: all cores
};

struct Segmentation {
  std::vector<int> labels;          // per point of the aligned cloud: segment id, or -1
  std::vector<PlaneSegment> segments;
};

// Planar segments of a cloud already in the aligned frame (z up, floor at z = 0). Every length
// threshold is derived from the cloud's own point spacing, so the result does not depend on scale.
Segmentation SegmentPlanes(const PointCloud& aligned, const SegmentOptions& options);

// WS/aligned/: alignment.json, segments.json, segments.ply, cloud.ply (the aligned cloud).
void WriteAlignedOutputs(const std::filesystem::path& dir, const Alignment& alignment, const PointCloud& aligned,
                         const Segmentation& segmentation);
// Reads alignment.json / segments.json as WriteAlignedOutputs wrote them (kBadInput on errors).
Alignment ReadAlignmentJson(const std::filesystem::path& file);
std::vector<PlaneSegment> ReadSegmentsJson(const std::filesystem::path& file);

}  // namespace metricsfm
