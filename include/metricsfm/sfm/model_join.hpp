// Joining two sparse models that COLMAP's incremental mapper built from one collection and that
// share registered images: after the first model stops growing, COLMAP starts a second one and
// may register some of the first model's images in it too. Its `model_merger` needs several
// shared images; one shared camera already fixes the rotation and the translation between the
// two models' frames, and the keypoints of that camera triangulated in both models fix the scale
// (each point's depth along the same ray, in one model against the other).
#pragma once

#include <cstddef>
#include <optional>

#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/similarity.hpp"

namespace metricsfm {

struct ModelJoinOptions {
  // Keypoints of shared images triangulated in both models, each giving one depth ratio: fewer
  // than this many agreeing ratios is no evidence of the scale.
  int min_agreeing_points = 5;
  // A ratio agrees when within this relative distance of the median ratio.
  double max_ratio_deviation = 0.05;
  // And the agreeing ratios must be at least this share of all of them.
  double min_agreeing_share = 0.6;
  void Check() const;
};

struct ModelJoin {
  Similarity other_to_ref;  // maps the other model's frame onto the reference model's
  std::size_t shared_images = 0;
  std::size_t points = 0;     // keypoints of shared images triangulated in both models
  std::size_t agreeing = 0;   // of those, the ones whose depth ratio agrees with the scale
  std::uint32_t anchor_image = 0;  // the shared image whose pose gave rotation and translation
};

// The similarity carrying `other` onto `ref` through the images both hold; nullopt when they share
// none or their common points do not agree on one scale (see ModelJoinOptions).
std::optional<ModelJoin> JoinThroughSharedImages(const Reconstruction& ref, const Reconstruction& other,
                                                 const ModelJoinOptions& options = {});

// Both models' cameras and image poses in `ref`'s frame (an image both hold keeps ref's pose;
// a camera both name keeps ref's intrinsics), every keypoint kept and none triangulated: the
// input of a triangulation from the matches with the poses fixed, then a bundle adjustment.
Reconstruction MergedPoses(const Reconstruction& ref, const Reconstruction& other, const Similarity& other_to_ref);

}  // namespace metricsfm
