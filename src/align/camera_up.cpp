// Up from the cameras of a COLMAP model. A handheld camera's x (right) axis stays level however
// far it is pitched, and its roll jitters around zero, so the up direction is the one most nearly
// perpendicular to all the x axes; the image -y axes only give its sign (and the direction when
// the cameras hardly turn, so that their x axes do not span the horizontal plane).
#include <Eigen/Eigenvalues>
#include <cmath>

#include "metricsfm/align.hpp"
#include "metricsfm/io/reconstruction.hpp"

namespace metricsfm {

std::optional<Eigen::Vector3d> CameraUp(const Reconstruction& cameras) {
  if (cameras.images.empty()) return std::nullopt;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d ybar = Eigen::Vector3d::Zero();
  for (const auto& [id, im] : cameras.images) {
    const Eigen::Matrix3d Rt = im.RotationWorldToCamera().transpose();  // columns: camera axes in the world
    const Eigen::Vector3d x = Rt.col(0);
    M += x * x.transpose();
    ybar -= Rt.col(1);
  }
  const double n = static_cast<double>(cameras.images.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  // x axes spread over the horizontal plane: at least +-15 degrees of turning.
  const double kMinSpread = std::pow(std::sin(15.0 * M_PI / 180.0), 2);
  Eigen::Vector3d up;
  if (es.eigenvalues()(1) / n > kMinSpread) {
    up = es.eigenvectors().col(0);
  } else {
    const Eigen::Vector3d common_x = es.eigenvectors().col(2);
    up = ybar - ybar.dot(common_x) * common_x;
    if (up.norm() < 1e-9) return std::nullopt;
  }
  up.normalize();
  if (up.dot(ybar) < 0) up = -up;
  return up;
}

}  // namespace metricsfm
