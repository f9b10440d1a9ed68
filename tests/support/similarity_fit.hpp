// Test helper: a similarity fit of reconstructed to true camera centres.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>


namespace metricsfm::test {

struct SimilarityFit {
  double scale = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double rms = 0;  // residual after the fit, in the target's units
};
// Least-squares similarity (Umeyama) mapping `from` onto `to`, matched by name.
SimilarityFit FitSimilarity(const std::map<std::string, Eigen::Vector3d>& from,
                            const std::map<std::string, Eigen::Vector3d>& to);

}  // namespace metricsfm::test
