#include "support/random_transforms.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace metricsfm::test {

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

Similarity RandomSimilarity(std::mt19937_64& rng, double log10_lo, double log10_hi) {
  // Four Gaussian draws leave no value cached in a normal_distribution, so a fresh one for the
  // translation draws what the rotation's would have.
  Similarity s;
  s.R = RandomRotation(rng);
  std::uniform_real_distribution<double> u(log10_lo, log10_hi);
  s.scale = std::pow(10.0, u(rng));
  std::normal_distribution<double> g;
  s.t = s.scale * 5.0 * Eigen::Vector3d(g(rng), g(rng), g(rng));
  return s;
}

metricsfm::Similarity RandomInputTransform(std::mt19937_64& rng, double lo, double hi) {
  metricsfm::Similarity s;
  s.scale = std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
  s.rotation = RandomRotation(rng);
  std::uniform_real_distribution<double> u(-5, 5);
  s.translation = Eigen::Vector3d(u(rng), u(rng), u(rng)) * s.scale;
  return s;
}

}  // namespace metricsfm::test
