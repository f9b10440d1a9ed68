// Joining two models through shared images: rotation and translation from one shared camera's
// two poses, scale from the depths of the points both models triangulated from that camera's
// keypoints (in camera coordinates a point's depth in one model is the scale times its depth in
// the other, whatever the frames).
#include "metricsfm/sfm/model_join.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "metricsfm/error.hpp"
#include "metricsfm/options.hpp"

namespace metricsfm {
namespace {

// Depth of a model point in an image's camera.
double Depth(const Image& image, const Eigen::Vector3d& x) {
  return (image.RotationWorldToCamera() * x + image.tvec).z();
}

struct Ratios {
  std::vector<double> values;
  std::map<std::uint32_t, std::size_t> per_image;
};

// ref depth / other depth for every keypoint of a shared image triangulated in both, in front of
// the camera in both.
Ratios DepthRatios(const Reconstruction& ref, const Reconstruction& other) {
  Ratios r;
  for (const auto& [id, a] : ref.images) {
    const auto it = other.images.find(id);
    if (it == other.images.end()) continue;
    const Image& b = it->second;
    r.per_image[id] = 0;
    const std::size_t n = std::min(a.points2D.size(), b.points2D.size());
    for (std::size_t k = 0; k < n; ++k) {
      const auto pa = ref.points3D.find(a.points2D[k].point3D_id);
      const auto pb = other.points3D.find(b.points2D[k].point3D_id);
      if (pa == ref.points3D.end() || pb == other.points3D.end()) continue;
      const double za = Depth(a, pa->second.xyz), zb = Depth(b, pb->second.xyz);
      if (!(za > 0 && zb > 0)) continue;
      r.values.push_back(za / zb);
      ++r.per_image[id];
    }
  }
  return r;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

void ModelJoinOptions::Check() const {
  CheckRange("ModelJoinOptions.min_agreeing_points", min_agreeing_points, 1, 1000000);
  CheckRange("ModelJoinOptions.max_ratio_deviation", max_ratio_deviation, 1e-6, 1.0);
  CheckRange("ModelJoinOptions.min_agreeing_share", min_agreeing_share, 0.0, 1.0);
}

std::optional<ModelJoin> JoinThroughSharedImages(const Reconstruction& ref, const Reconstruction& other,
                                                 const ModelJoinOptions& options) {
  options.Check();
  const Ratios ratios = DepthRatios(ref, other);
  if (ratios.per_image.empty() || ratios.values.empty()) return std::nullopt;
  const double median = Median(ratios.values);
  std::vector<double> agreeing;
  for (double v : ratios.values)
    if (std::abs(v / median - 1) <= options.max_ratio_deviation) agreeing.push_back(v);
  if (static_cast<int>(agreeing.size()) < options.min_agreeing_points ||
      agreeing.size() < options.min_agreeing_share * static_cast<double>(ratios.values.size()))
    return std::nullopt;
  ModelJoin join;
  join.shared_images = ratios.per_image.size();
  join.points = ratios.values.size();
  join.agreeing = agreeing.size();
  // The geometric mean of the agreeing ratios; the anchor is the shared image holding most points.
  double log_sum = 0;
  for (double v : agreeing) log_sum += std::log(v);
  const double s = std::exp(log_sum / static_cast<double>(agreeing.size()));
  join.anchor_image = std::max_element(ratios.per_image.begin(), ratios.per_image.end(),
                                       [](const auto& x, const auto& y) { return x.second < y.second; })->first;
  // s * (R_b X_b + t_b) = R_a X_a + t_a  =>  X_a = s R_a^T R_b X_b + R_a^T (s t_b - t_a).
  const Image& a = ref.images.at(join.anchor_image);
  const Image& b = other.images.at(join.anchor_image);
  const Eigen::Matrix3d Ra = a.RotationWorldToCamera(), Rb = b.RotationWorldToCamera();
  join.other_to_ref.scale = s;
  join.other_to_ref.rotation = Ra.transpose() * Rb;
  join.other_to_ref.translation = Ra.transpose() * (s * b.tvec - a.tvec);
  return join;
}

Reconstruction MergedPoses(const Reconstruction& ref, const Reconstruction& other, const Similarity& other_to_ref) {
  Reconstruction merged;
  merged.cameras = ref.cameras;
  for (const auto& [id, camera] : other.cameras) merged.cameras.emplace(id, camera);
  const auto cleared = [](Image image) {
    for (Point2D& p : image.points2D) p.point3D_id = kInvalidPoint3DId;
    return image;
  };
  for (const auto& [id, image] : ref.images) merged.images.emplace(id, cleared(image));
  // x_cam = R_i X_b + t_i and X_b = R^T (X_a - t) / s: scaled by s, R_i' = R_i R^T, t_i' = s t_i - R_i' t.
  const Eigen::Matrix3d& R = other_to_ref.rotation;
  for (const auto& [id, image] : other.images) {
    if (merged.images.count(id)) continue;
    Image moved = cleared(image);
    const Eigen::Matrix3d Ri = image.RotationWorldToCamera() * R.transpose();
    moved.qvec = RotationToQuaternion(Ri);
    moved.tvec = other_to_ref.scale * image.tvec - Ri * other_to_ref.translation;
    merged.images.emplace(id, std::move(moved));
  }
  return merged;
}

}  // namespace metricsfm
