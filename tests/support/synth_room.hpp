// Test helpers for the align and segment stages: generated rooms with their truth cameras,
// moved by a random similarity so that the input has an arbitrary scale, rotation and origin.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "metricsfm/align.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/synth.hpp"
#include "support/random_transforms.hpp"

namespace metricsfm::test {

struct SynthRoomInput {
  SynthScene scene;           // truth: metres, z up, floor at z = 0
  Similarity to_input;        // truth -> input
  PointCloud cloud;           // scan of the scene in input coordinates
  Reconstruction cameras;     // truth cameras in input coordinates
  Eigen::Vector3d true_up;    // up in input coordinates
  double mean_camera_height;  // metres (truth)
};

// The scan of room `seed` at `spacing` metres, moved by `sim`.
SynthRoomInput MakeSynthRoom(std::uint64_t seed, double spacing, const Similarity& sim, double roll_jitter_deg = 3);

PointCloud Transform(const PointCloud& cloud, const Similarity& sim);
Reconstruction Transform(const Reconstruction& model, const Similarity& sim);

// A scan (metres, the scene's frame) whose ceiling is kept only inside `keep` in plan: scans
// rarely hold the whole ceiling. Colours and normals follow their points.
PointCloud KeepCeilingInside(const PointCloud& scan, const SynthScene& scene, const Eigen::Vector2d& keep_min,
                             const Eigen::Vector2d& keep_max);

// Angle between two directions, degrees.
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// Floor error of an alignment of `room`, as a fraction of the mean camera height: the recovered
// height of the true floor under the room's centre.
double FloorError(const SynthRoomInput& room, const Alignment& alignment);

}  // namespace metricsfm::test
