// Gravity and floor alignment (issue #5): which way is up and where the floor is, in the
// model's own (arbitrary) units. The aligned frame is right-handed, z up, floor at z = 0:
//   p_aligned = rotation * p_input + (0, 0, -floor_offset)
#pragma once

#include <Eigen/Core>
#include <string>

namespace metricsfm {

struct Alignment {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // input to aligned
  double floor_offset = 0.0;           // height of the floor along up, in input units (after rotation)
  Eigen::Vector3d up_input = Eigen::Vector3d::UnitZ();  // up in input coordinates (unit)
  double confidence = 0.0;             // 0..1
  bool floor_found = false;            // false: the lowest horizontal support, not a floor
  std::string up_source;               // "cameras+planes", "planes", ...

  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const {
    return rotation * p - Eigen::Vector3d(0, 0, floor_offset);
  }
};

}  // namespace metricsfm

#include <optional>

namespace metricsfm {

struct Reconstruction;
struct PointCloud;

struct AlignOptions {
  int threads = 0;  // 0: all cores
};

// Up direction and floor of `cloud` (model units, any scale). With `cameras` (a COLMAP model of
// the same scene) the images' up axes seed the estimate and the floor is chosen below every
// camera; without, planes alone decide. Throws kBadInput for clouds it cannot align (empty,
// no horizontal plane, ...), naming `source`.
Alignment EstimateAlignment(const PointCloud& cloud, const Reconstruction* cameras, const AlignOptions& options,
                            const std::string& source);

}  // namespace metricsfm
