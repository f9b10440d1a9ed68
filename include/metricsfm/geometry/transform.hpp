// One similarity applied to what the pipeline carries: COLMAP models and point clouds. Every stage that moves data between frames uses these.
#pragma once

#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/similarity.hpp"

namespace metricsfm {

// Applies `t` to a model (points, camera poses: x_cam scales with the world) or a cloud
// (positions; normals rotated; colours and scalar fields kept).
Reconstruction TransformModel(const Reconstruction& model, const Similarity& t);
PointCloud TransformCloud(const PointCloud& cloud, const Similarity& t);

}  // namespace metricsfm
