// Test fixture: OpenCV SIFT features into a COLMAP database, COLMAP matching and mapping
// through our runner, and a similarity fit of reconstructed to true camera centres. The
// features stage proper (issue #4) will replace the extraction here.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>

#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/sfm/colmap_runner.hpp"

namespace metricsfm::test {

// SIFT for every image in `images` (sorted by name) into a new database with one shared
// SIMPLE_RADIAL camera of focal length `focal`. Keypoints shift by +0.5 px into COLMAP's pixel
// convention; descriptors are RootSIFT scaled to 512 as COLMAP's matcher expects.
void WriteSiftDatabase(const std::filesystem::path& images, const std::filesystem::path& db_path, double focal,
                       int max_features = 4000);

// exhaustive or sequential matching, then mapper; returns the largest model (sparse/<k>).
Reconstruction MatchAndMap(const ColmapRunner& colmap, const std::filesystem::path& ws, const std::filesystem::path& images,
                           bool sequential);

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
