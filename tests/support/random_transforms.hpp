// Random rigid and similarity transforms for tests that must hold in any frame and at any scale.
#pragma once

#include <Eigen/Core>
#include <random>

#include "metricsfm/similarity.hpp"

namespace metricsfm::test {

// The align and segment tests' own similarity. Its Apply multiplies (scale * R) * p, which the
// library's metricsfm::Similarity does not; kept apart so that those tests' inputs stay the same.
struct Similarity {
  double scale = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const { return scale * R * p + t; }
};

// A uniformly random rotation (a normalised Gaussian quaternion).
Eigen::Matrix3d RandomRotation(std::mt19937_64& rng);

// A uniformly random rotation, scale 10^U(log_lo, log_hi), translation of a few room sizes.
Similarity RandomSimilarity(std::mt19937_64& rng, double log10_lo = -2, double log10_hi = 2);

// Scale log-uniform in [lo, hi], random rotation, translation of a few metres (input units).
metricsfm::Similarity RandomInputTransform(std::mt19937_64& rng, double lo, double hi);

}  // namespace metricsfm::test
