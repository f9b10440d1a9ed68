#include "metricsfm/geometry/transform.hpp"

namespace metricsfm {

Reconstruction TransformModel(const Reconstruction& model, const Similarity& t) {
  Reconstruction out = model;
  const Eigen::Matrix3d Rt = t.rotation.transpose();
  for (auto& [id, p] : out.points3D) p.xyz = t.Apply(p.xyz);
  for (auto& [id, im] : out.images) {
    // x_cam' = s x_cam = R_i R^T (X' - t) + s t_i.
    const Eigen::Matrix3d Ri = im.RotationWorldToCamera() * Rt;
    im.tvec = t.scale * im.tvec - Ri * t.translation;
    im.qvec = RotationToQuaternion(Ri);
  }
  return out;
}

PointCloud TransformCloud(const PointCloud& cloud, const Similarity& t) {
  PointCloud out = cloud;
  const Eigen::Matrix3f R = t.rotation.cast<float>();
  for (auto& p : out.positions) p = t.Apply(p.cast<double>()).cast<float>();
  for (auto& n : out.normals) n = R * n;
  return out;
}

}  // namespace metricsfm
