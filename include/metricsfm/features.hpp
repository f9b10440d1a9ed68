// The features stage: OpenCV SIFT keypoints and descriptors for every image, written into the
// COLMAP database in COLMAP's conventions (pixel centres at +0.5, descriptors scaled to 512).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "metricsfm/options.hpp"
#include "metricsfm/io/database.hpp"

namespace metricsfm {

struct FeatureOptions {
  int max_features = 8192;      // per image, strongest first
  int max_image_size = 3200;    // longer side; larger images are reduced for extraction (as COLMAP)
  bool root_sift = true;        // L1-normalise and square-root (COLMAP's default L1_ROOT)
  double contrast_threshold = 0.02;  // OpenCV's default 0.04 finds few features on faint room textures
  int threads = 0;              // 0 = all cores

  void Check() const;  // kUsage naming the flag (--max-features, --sift-contrast)
  OptionList ToList() const;  // what changes the output (not threads)
};

struct FeatureJob {
  std::uint32_t image_id = 0;
  std::filesystem::path path;
};

struct FeatureStats {
  std::size_t images = 0;
  std::size_t keypoints = 0;
  double seconds = 0;
};

// Keypoints and descriptors of one image (COLMAP's conventions).
void ExtractSift(const std::filesystem::path& image, const FeatureOptions& options, Keypoints& keypoints,
                 Descriptors& descriptors);

// All jobs on a pool of threads; results are written to `db` in one transaction by the calling
// thread. Throws kBadInput naming an image that cannot be read.
FeatureStats ExtractFeatures(const std::vector<FeatureJob>& jobs, Database& db, const FeatureOptions& options);

}  // namespace metricsfm
