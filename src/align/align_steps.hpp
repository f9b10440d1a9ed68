// Internal to src/align: the steps of EstimateAlignment on the plane analysis, up from the
// planes (plane_up.cpp) and the floor (floor.cpp).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "metricsfm/align.hpp"
#include "metricsfm/geometry/plane_analysis.hpp"
#include "metricsfm/io/point_cloud.hpp"

namespace metricsfm {
struct Reconstruction;
}

namespace metricsfm::align {

constexpr double kDeg = M_PI / 180.0;

struct PlaneInfo {
  Eigen::Vector3d normal, centroid;
  double weight;  // voxels: proportional to area, as the voxels sample surfaces evenly
  int region;
};

// Regions that are planes: rms thickness below a fifth of their smaller in-plane spread.
std::vector<PlaneInfo> PlanarRegions(const geometry::PlaneAnalysis& a);

// Least squares up for planes classified around `u`: horizontal normals parallel to it,
// vertical ones perpendicular. *horizontal_weight gets the weight of the horizontal ones.
Eigen::Vector3d RefineUp(const std::vector<PlaneInfo>& planes, Eigen::Vector3d u, double window_deg,
                         double* horizontal_weight);

// Sign of up without cameras: a margin in [-1, 1]; positive means `u` points up.
double UpSignEvidence(const geometry::PlaneAnalysis& a, const std::vector<PlaneInfo>& planes, const Eigen::Vector3d& u);

// The voxels' extent along an axis, from their 1st to their 99th percentile of `heights` (their
// positions along it): the room box's two ends, a few stray voxels aside.
struct AxisSpan {
  double lo = 0, hi = 0;
};
AxisSpan VoxelSpan(std::vector<double> heights);

// For each axis: of the objects off the box's six faces (connected voxels), the share by voxels
// that reaches one end of the axis and not the other, the two ends' shares subtracted (1: every
// object stands on one end, as furniture on the floor).
std::vector<double> OneEndContact(const geometry::PlaneAnalysis& a, const std::vector<Eigen::Vector3d>& axes);

// Without cameras: the axis of the dominant Manhattan frame that is most likely up; `ambiguity`
// gets the second-best score over the best.
Eigen::Vector3d ManhattanUp(const std::vector<PlaneInfo>& planes, const geometry::PlaneAnalysis& a, double* ambiguity);

// The floor along up `u`: floor_offset, floor_share, floor_found and the camera heights of `al`,
// with warnings where the floor is unclear.
void PlaceFloor(const PointCloud& cloud, const Reconstruction* cameras, const std::vector<PlaneInfo>& planes,
                const geometry::PlaneAnalysis& a, const Eigen::Vector3d& u, const AlignOptions& opt, Alignment& al);

}  // namespace metricsfm::align
