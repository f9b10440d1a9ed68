// Gravity and floor alignment: which way is up and where the floor is, in the
// model's own (arbitrary) units. The aligned frame is right-handed, z up, floor at z = 0:
//   p_aligned = rotation * p_input + (0, 0, -floor_offset)
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "metricsfm/similarity.hpp"

namespace metricsfm {

struct Alignment {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // input to aligned
  double floor_offset = 0.0;           // height of the floor along up, in input units (after rotation)
  Eigen::Vector3d up_input = Eigen::Vector3d::UnitZ();  // up in input coordinates (unit)
  double confidence = 0.0;             // 0..1
  bool floor_found = false;            // false: the lowest horizontal support, not a floor
  double floor_share = 0.0;            // share of the cloud's voxels on the floor's level (found: >= 2 %)
  std::string up_source;               // "cameras+planes", "planes", ...
  std::size_t points = 0;              // finite input points used
  std::size_t nonfinite_points = 0;    // input points skipped for NaN/infinite coordinates
  double camera_plane_angle_deg = -1;  // angle between the cameras' up and the planes' up (-1: no cameras)
  double min_camera_height = 0, max_camera_height = 0, mean_camera_height = 0;  // aligned frame; 0 without cameras
  std::size_t cameras = 0;             // images whose up axes were used
  // Up from the images' vertical edges (when images were given; see UpFromVerticalLines):
  std::size_t vertical_lines = 0;      // inlier segments (0: not used)
  std::size_t vertical_line_images = 0;
  double vertical_lines_sigma_deg = -1;   // the fit's standard error (-1: not used)
  double line_plane_angle_deg = -1;       // between the lines' up and the cameras' and planes' up
  std::vector<std::string> warnings;

  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const {
    return rotation * p - Eigen::Vector3d(0, 0, floor_offset);
  }
  // The same as a similarity (scale 1).
  Similarity AsSimilarity() const {
    Similarity s;
    s.rotation = rotation;
    s.translation = Eigen::Vector3d(0, 0, -floor_offset);
    return s;
  }
};

}  // namespace metricsfm

#include <optional>

#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/options.hpp"
#include "metricsfm/segment.hpp"

namespace metricsfm {

struct Reconstruction;

struct VerticalLinesOptions {
  double min_length_px = 20;      // shorter segments are not direction-precise enough
  int max_image_size = 1600;      // longer side of the image the segments are detected on
  double start_window_deg = 5;    // how far from the initial up a vertical edge may point
  double inlier_deg = 2.0;        // final window: Tukey's biweight scale, about 3x the edges' rms
  int min_lines = 40;             // fewer inliers: not used
  int min_images = 3;
  double min_conditioning = 0.02; // of the information about up's two tilt angles
  int threads = 0;                // 0: all cores

  void Check() const;             // kUsage naming the option
  OptionList ToList() const;      // what changes the output (not threads)
};

struct VerticalLines {
  bool found = false;             // enough vertical edges, well spread; else `reason`
  std::string reason;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // model frame; same side as the initial up
  std::size_t images_read = 0, segments = 0;      // images with segments, segments of at least min_length_px
  std::size_t lines = 0, images = 0;              // inliers and the images they come from
  double rms_deg = 0;             // inliers' weighted angular rms
  double sigma_deg = 0;           // standard error of up (the weaker of its two tilt angles)
  double conditioning = 0;
};

// Up as the vertical vanishing direction of the posed images of `model` found under `images`
// (by the model's image names; images whose size differs from their camera's are skipped):
// LSD line segments (OpenCV), unprojected through each camera model, and a robust fit of the
// direction lying in the planes of the vertical ones, started from `initial_up` (within
// options.start_window_deg). Returns found = false, with the reason, when too few vertical edges
// support it.
VerticalLines UpFromVerticalLines(const Reconstruction& model, const std::filesystem::path& images,
                                  const Eigen::Vector3d& initial_up, const VerticalLinesOptions& options);

struct AlignOptions {
  int threads = 0;  // 0: all cores
  // Every length below is a multiple of the cloud's own point spacing (scale-free).
  int k_neighbors = 20;
  double voxel_factor = 4.0;        // coarser than segmentation: the alignment needs the big planes only
  double smoothness_deg = 5.0;
  double curvature = 0.08;
  int min_region_voxels = 20;
  double horizontal_deg = 10.0;     // final window around up for horizontal / level for vertical planes
  // When the lowest large horizontal support has over 3 % of the cloud below it, the points below
  // are analysed again at this finer voxel factor for a floor (0 = never).
  double finer_floor_voxel_factor = 2.5;
  bool manhattan_yaw = true;        // turn about up so that the dominant walls face x and y
  // The images of the cameras' model: when set, up is taken from their vertical edges where
  // enough of them agree (UpFromVerticalLines), else from the cameras and planes as before.
  std::filesystem::path images;
  VerticalLinesOptions lines;

  void Check() const;             // kUsage naming the option
  OptionList ToList() const;      // what changes the output (not threads)
};

// Up direction and floor of `cloud` (model units, any scale). With `cameras` (a COLMAP model of
// the same scene) the images' up axes seed the estimate and the floor is chosen below every
// camera; without, planes alone decide. Throws kBadInput for clouds it cannot align (empty,
// no horizontal plane, ...), naming `source`.
// Bad input (all ErrorKind::kBadInput, exit code 3): empty cloud; no finite point; too few points;
// a single plane (nothing to tell its two sides apart); no horizontal plane. Points with NaN
// coordinates are skipped and counted (nonfinite_points, a warning).
Alignment EstimateAlignment(const PointCloud& cloud, const Reconstruction* cameras, const AlignOptions& options,
                            const std::string& source);

// Up from the images alone: the direction most nearly perpendicular to every camera's x (right)
// axis (pitch-free; roll averages out), signed by the cameras' -y axes; falls back to the mean
// -y axis projected off the common x axis when the cameras barely turn. Input (model) frame.
// nullopt with fewer than one image.
std::optional<Eigen::Vector3d> CameraUp(const Reconstruction& cameras);

// The cloud in the aligned frame: positions, normals (rotated) and colours; scalar fields kept.
PointCloud ApplyAlignment(const PointCloud& cloud, const Alignment& alignment);

// A COLMAP model's points3D as a cloud (xyz, rgb), for aligning a sparse model.
PointCloud CloudFromModel(const Reconstruction& model);

struct AlignedScene {
  Alignment alignment;
  PointCloud cloud;            // aligned: z up, floor at z = 0; normals from the segmentation when the input had none
  Segmentation segmentation;   // of `cloud`
};

// The stage's top-level entry (what `metricsfm align` runs): EstimateAlignment, ApplyAlignment,
// SegmentPlanes (ceiling searched above the highest camera), with progress on stderr. The pipeline
// writes the result (WriteAlignedScene). Errors as EstimateAlignment.
AlignedScene AlignAndSegment(const PointCloud& cloud, const Reconstruction* cameras, const AlignOptions& align_options,
                             const SegmentOptions& segment_options, const std::string& source);

}  // namespace metricsfm
