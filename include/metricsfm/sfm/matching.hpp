// Feature matching with geometric verification, our own (exact nearest neighbours + RANSAC), writing the
// same two tables COLMAP's matchers write (matches, two_view_geometries), so that `colmap
// mapper` reads our result as it reads its own.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "metricsfm/options.hpp"
#include "metricsfm/io/database.hpp"

namespace metricsfm {

struct MatchOptions {
  double max_ratio = 0.8;          // Lowe's ratio test
  bool cross_check = true;         // keep only mutual best matches
  double max_error_px = 4.0;       // RANSAC threshold (COLMAP's default max_error)
  double confidence = 0.999;
  int min_inliers = 15;
  double min_inlier_ratio = 0.25;
  int threads = 0;                 // 0 = all cores
  // Features of at most this many images are held at once (8192 RootSIFT features are 4 MB an
  // image): the pairs are matched in tiles of images, each image read again for each tile it is in.
  int max_images_held = 256;

  void Check() const;
  OptionList ToList() const;  // what changes the output (not threads)
};

// Image pairs to match. Exhaustive: all i < j. Sequential: each image with the next `overlap`
// ones, and with `quadratic` also those 2^k ahead (loop closure along ordered captures).
std::vector<std::pair<std::uint32_t, std::uint32_t>> ExhaustivePairs(const std::vector<std::uint32_t>& image_ids);
std::vector<std::pair<std::uint32_t, std::uint32_t>> SequentialPairs(const std::vector<std::uint32_t>& image_ids,
                                                                     int overlap, bool quadratic);

struct MatchStats {
  std::size_t pairs = 0, verified = 0;
  std::size_t raw_matches = 0, inlier_matches = 0;
  std::size_t images_read = 0, most_images_held = 0;  // feature reads from the database, and the most held at once
  double seconds = 0;
};

// Matches the listed pairs from the features in `db` and writes matches and verified
// geometries. Uses the database's cameras for the essential-matrix test when they have a focal
// prior; otherwise the fundamental matrix alone decides.
MatchStats MatchAndVerify(Database& db, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs,
                          const MatchOptions& options);

}  // namespace metricsfm
