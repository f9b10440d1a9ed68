// Test helpers for the align and segment stages: generated rooms with their truth cameras,
// moved by a random similarity so that the input has an arbitrary scale, rotation and origin.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "metricsfm/align.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/synth.hpp"

namespace metricsfm::test {

struct Similarity {
  double scale = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const { return scale * R * p + t; }
};

// A uniformly random rotation, scale 10^U(log_lo, log_hi), translation of a few room sizes.
Similarity RandomSimilarity(std::mt19937_64& rng, double log10_lo = -2, double log10_hi = 2);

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

// Angle between two directions, degrees.
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// Floor error of an alignment of `room`, as a fraction of the mean camera height: the recovered
// height of the true floor under the room's centre.
double FloorError(const SynthRoomInput& room, const Alignment& alignment);

}  // namespace metricsfm::test
