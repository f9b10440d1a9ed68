#include "support/similarity_fit.hpp"

#include <Eigen/Geometry>
#include <algorithm>

#include "metricsfm/error.hpp"

namespace metricsfm::test {

SimilarityFit FitSimilarity(const std::map<std::string, Eigen::Vector3d>& from,
                            const std::map<std::string, Eigen::Vector3d>& to) {
  std::vector<std::string> names;
  for (const auto& [name, p] : from)
    if (to.count(name)) names.push_back(name);
  if (names.size() < 3) throw Error(ErrorKind::kInternal, "FitSimilarity: fewer than 3 common names");
  Eigen::Matrix3Xd A(3, static_cast<Eigen::Index>(names.size())), B = A;
  for (std::size_t i = 0; i < names.size(); ++i) {
    A.col(static_cast<Eigen::Index>(i)) = from.at(names[i]);
    B.col(static_cast<Eigen::Index>(i)) = to.at(names[i]);
  }
  const Eigen::Matrix4d T = Eigen::umeyama(A, B, true);
  SimilarityFit fit;
  fit.scale = T.block<3, 3>(0, 0).col(0).norm();
  fit.R = T.block<3, 3>(0, 0) / fit.scale;
  fit.t = T.block<3, 1>(0, 3);
  double sum = 0;
  for (Eigen::Index i = 0; i < A.cols(); ++i) sum += ((fit.scale * fit.R * A.col(i) + fit.t) - B.col(i)).squaredNorm();
  fit.rms = std::sqrt(sum / static_cast<double>(A.cols()));
  return fit;
}

}  // namespace metricsfm::test
