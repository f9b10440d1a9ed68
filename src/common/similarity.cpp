#include "metricsfm/similarity.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <string>

#include "metricsfm/error.hpp"

namespace metricsfm {

Eigen::Matrix4d Similarity::Matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Similarity Similarity::After(const Similarity& first) const {
  Similarity out;
  out.scale = scale * first.scale;
  out.rotation = rotation * first.rotation;
  out.translation = scale * (rotation * first.translation) + translation;
  return out;
}

Similarity Similarity::Inverse() const {
  Similarity out;
  out.scale = 1.0 / scale;
  out.rotation = rotation.transpose();
  out.translation = -(out.rotation * translation) / scale;
  return out;
}

Similarity FitSimilarity(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                         bool with_scale) {
  if (from.size() != to.size() || from.size() < 3)
    throw Error(ErrorKind::kBadInput, "fitting a transform needs at least 3 matched points, got " +
                                          std::to_string(std::min(from.size(), to.size())));
  Eigen::Matrix3Xd a(3, static_cast<Eigen::Index>(from.size())), b = a;
  for (std::size_t i = 0; i < from.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = from[i];
    b.col(static_cast<Eigen::Index>(i)) = to[i];
  }
  const Eigen::Matrix4d t = Eigen::umeyama(a, b, with_scale);
  Similarity s;
  s.scale = t.topLeftCorner<3, 3>().col(0).norm();
  s.rotation = t.topLeftCorner<3, 3>() / s.scale;
  s.translation = t.topRightCorner<3, 1>();
  return s;
}

}  // namespace metricsfm
