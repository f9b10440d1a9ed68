// Plane segmentation of an aligned cloud: planar segments with their heights above the floor, in
// model units, which the scale estimator reads.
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
  double thickness = 0.0;           // rms distance of the points from the plane (model units)
  // Horizontal surfaces above the floor: the share of the outline (where nothing of the room rises
  // above it) under which a surface reaches down toward the floor, as a box's sides do (a cabinet,
  // a counter's fronts, a sofa) and a table's or a chair's legs do not. -1 where unknown.
  double side_cover = -1.0;
};

}  // namespace metricsfm

#include <filesystem>
#include <optional>
#include <string>

#include "metricsfm/options.hpp"

namespace metricsfm {

struct PointCloud;
struct Alignment;

struct SegmentOptions {
  int k_neighbors = 20;             // normals and region growing neighbourhoods
  double smoothness_deg = 8.0;      // region growing: max angle between neighbouring normals (thin slabs tilt
                                    // k-nearest-neighbour normals by a few degrees; layers are split afterwards)
  double curvature = 0.1;           // region growing: max curvature of a seed
  int threads = 0;                  // 0: all cores
  // Every length below is a multiple of the cloud's own point spacing (scale-free).
  double voxel_factor = 2.5;        // voxel edge = voxel_factor * the cloud's median point spacing (thin slabs such as
                                    // table tops need voxels thicker than the slab for clean normals)
  int min_segment_voxels = 30;      // smaller regions stay unlabelled
  double horizontal_deg = 10.0;     // horizontal: normal within this of up; vertical: within this of level
  // Ceiling: highest horizontal segment above this height (e.g. the highest camera) whose area is at
  // least ceiling_min_area_ratio of the largest horizontal segment's.
  double min_ceiling_height = 0.0;
  double ceiling_min_area_ratio = 0.25;
  // A ceiling captured sparsely (a scan that saw a fifth of it) is still the ceiling: the highest
  // horizontal layer above min_ceiling_height holding at least ceiling_min_sparse_area_ratio of the
  // largest horizontal segment's area with at most ceiling_max_above_share of the cloud above it.
  // Furniture always has the walls rising above it.
  double ceiling_min_sparse_area_ratio = 0.02;
  double ceiling_max_above_share = 0.005;
  // Such a layer also spans at least this share of the largest horizontal segment's length in plan.
  double ceiling_min_plan_span = 0.15;
  // Measure each horizontal top's side cover (PlaneSegment::side_cover): is it a box or on legs.
  bool measure_side_cover = true;

  void Check() const;               // kUsage naming the option
  OptionList ToList() const;        // what changes the output (not threads)
};

struct Segmentation {
  std::vector<int> labels;          // per point of the aligned cloud: segment id, or -1
  std::vector<PlaneSegment> segments;  // id == index, largest (most points) first
  double point_spacing = 0.0;       // median nearest-neighbour distance of the input (model units)
  double voxel_size = 0.0;          // voxel edge used (model units)
  std::optional<double> ceiling_height;  // point-weighted height of the ceiling segments
  std::vector<Eigen::Vector3f> point_normals;  // per point: unit normal of its voxel (NaN where none),
                                               // oriented up for floors, into the room for walls
};

// Planar segments of a cloud already in the aligned frame (z up, floor at z = 0). Every length
// threshold is derived from the cloud's own point spacing, so the result does not depend on scale.
// Throws kBadInput (naming `source`) for an empty cloud, one without finite points or with too few.
// Points with NaN/infinite coordinates are skipped (label -1).
Segmentation SegmentPlanes(const PointCloud& aligned, const SegmentOptions& options);
Segmentation SegmentPlanes(const PointCloud& aligned, const SegmentOptions& options, const std::string& source);

const char* SegmentClassName(SegmentClass c);  // "horizontal", "vertical", "other"

// The aligned cloud as written to segments.ply: a colour per segment (grey for none), scalar
// fields "segment" (id or -1) and "class" (0 horizontal, 1 vertical, 2 other, -1 none).
PointCloud SegmentsCloud(const PointCloud& aligned, const Segmentation& segmentation);


}  // namespace metricsfm
