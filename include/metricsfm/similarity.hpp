// One similarity transform p' = scale * rotation * p + translation: what the scale stage
// estimates (input to metres) and what evaluation fits (model to reference). Shared by every
// stage so that there is one convention for composing and printing it.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace metricsfm {

struct Similarity {
  double scale = 1;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const { return scale * (rotation * p) + translation; }
  Eigen::Matrix4d Matrix() const;                    // 4x4, homogeneous
  Similarity After(const Similarity& first) const;  // this o first
  Similarity Inverse() const;
};

// Least squares (Umeyama) mapping `from` onto `to` (matched by index); with_scale = false gives
// the best rigid motion (scale 1). Throws kBadInput with fewer than 3 pairs or sizes that differ.
Similarity FitSimilarity(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                         bool with_scale);

}  // namespace metricsfm
