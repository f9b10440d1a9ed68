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
  Eigen::Vector3f Center() const { return -(R.transpose() * t); }
};

// Loads <dense>/sparse and <dense>/images (grey, resized so the longer side is at most
// max_image_size) and picks source views and depth ranges from the sparse points.
std::vector<View> LoadViews(const std::filesystem::path& dense_dir, const MvsOptions& options);

// PatchMatch for one reference view; fills depth (1 channel, 0 = none) and normal (3 channels).
struct DepthNormal {
  DenseMap depth, normal;
  DenseMap cost;  // PatchMatch's matching cost (1 - NCC) where there is a depth; kept in memory only
  std::size_t valid = 0;
};
DepthNormal PatchMatchView(const std::vector<View>& views, int ref, const MvsOptions& options);

// Keeps the depths of `ref` that at least min_consistent source maps confirm.
DepthNormal GeometricFilter(const std::vector<View>& views, const std::vector<DepthNormal>& maps, int ref,
                            const MvsOptions& options);

// A large plane of the scene (wall, floor, ceiling, table top) found in the filtered maps,
// n . X + d = 0 in world coordinates; `mask` marks the cells of its (u, v) coordinates that it
// occupies (cell `cell`, origin (u0, v0)).
struct ScenePlane {
  Eigen::Vector3f n, u, v;
  float d = 0;
  float u0 = 0, v0 = 0, cell = 1;
  cv::Mat1b mask;
  bool Covers(const Eigen::Vector3f& X) const {
    const float a = (u.dot(X) - u0) / cell, b = (v.dot(X) - v0) / cell;
    if (!(a >= 0 && b >= 0 && a < float(mask.cols) && b < float(mask.rows))) return false;
    return mask(int(b), int(a)) != 0;
  }
};
// The scene's large planes from the filtered maps (scene_planes.cpp): floor and table tops by
// RANSAC over the precisely matched points, walls from a Manhattan layout.
std::vector<ScenePlane> DetectScenePlanes(const std::vector<View>& views, const std::vector<DepthNormal>& maps,
                                          const MvsOptions& options);

// `out` = maps[ref] with empty pixels filled from the planes where they are consistent with the
// other views (see planar_fill.cpp); returns how many were filled.
std::size_t FillFromScenePlanes(const std::vector<View>& views, const std::vector<DepthNormal>& maps,
                                const std::vector<ScenePlane>& planes, int ref, const MvsOptions& options,
                                DepthNormal& out);

}  // namespace metricsfm::dense
