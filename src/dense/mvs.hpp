// Internal to src/dense: the views our multi-view stereo works on, and its two passes.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "metricsfm/dense.hpp"

namespace metricsfm::dense {

// One undistorted image at the working resolution with its pinhole camera. Pixel (col, row) is
// the point (col, row) for K, as COLMAP's stereo_fusion reads depth maps (it scales K by the map's
// size over the image's size).
struct View {
  std::string name;
  int width = 0, height = 0;           // working resolution
  cv::Mat gray;                        // CV_32F, 0..1, working resolution
  Eigen::Matrix3f K, Kinv;
  Eigen::Matrix3f R;                   // world to camera
  Eigen::Vector3f t;
  float depth_min = 0, depth_max = 0;  // from the sparse points it sees
  std::vector<int> sources;            // indices of its source views, best first
};

// Loads <dense>/sparse and <dense>/images (grey, resized so the longer side is at most
// max_image_size) and picks source views and depth ranges from the sparse points.
std::vector<View> LoadViews(const std::filesystem::path& dense_dir, const MvsOptions& options);

// PatchMatch for one reference view; fills depth (1 channel, 0 = none) and normal (3 channels).
struct DepthNormal {
  DenseMap depth, normal;
  std::size_t valid = 0;
};
DepthNormal PatchMatchView(const std::vector<View>& views, int ref, const MvsOptions& options);

// Keeps the depths of `ref` that at least min_consistent source maps confirm.
DepthNormal GeometricFilter(const std::vector<View>& views, const std::vector<DepthNormal>& maps, int ref,
                            const MvsOptions& options);

}  // namespace metricsfm::dense
