#include "sfm_fixture.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/io/database.hpp"

namespace fs = std::filesystem;

namespace metricsfm::test {

void WriteSiftDatabase(const fs::path& images, const fs::path& db_path, double focal, int max_features) {
  Database db(db_path);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(images)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  const cv::Mat first = cv::imread(files.at(0).string(), cv::IMREAD_GRAYSCALE);
  const auto cam_id = db.WriteCamera({MakeCamera(CameraModelId::kSimpleRadial, static_cast<std::uint64_t>(first.cols),
                                                 static_cast<std::uint64_t>(first.rows), focal),
                                      true});
  auto sift = cv::SIFT::create(max_features);
  db.BeginTransaction();
  for (const auto& f : files) {
    const cv::Mat gray = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    sift->detectAndCompute(gray, cv::noArray(), kps, desc);
    DatabaseImage im;
    im.name = f.filename().string();
    im.camera_id = cam_id;
    const auto id = db.WriteImage(im);
    Keypoints k;
    Descriptors d;
    for (std::size_t i = 0; i < kps.size(); ++i) {
      k.data.insert(k.data.end(), {kps[i].pt.x + 0.5f, kps[i].pt.y + 0.5f, kps[i].size / 2.0f,
                                   static_cast<float>(kps[i].angle * CV_PI / 180.0)});
      cv::Mat row = desc.row(static_cast<int>(i));
      row /= std::max(1e-12, cv::norm(row, cv::NORM_L1));
      cv::sqrt(row, row);
      for (int j = 0; j < 128; ++j)
        d.data.push_back(static_cast<std::uint8_t>(std::min(255.0f, std::round(512.0f * row.at<float>(j)))));
    }
    db.WriteKeypoints(id, k);
    db.WriteDescriptors(id, d);
  }
  db.Commit();
}

Reconstruction MatchAndMap(const ColmapRunner& colmap, const fs::path& ws, const fs::path& images, bool sequential) {
  const std::string db = (ws / "database.db").string();
  if (sequential)
    colmap.Run("matching", "sequential_matcher",
               {"--database_path", db, "--SiftMatching.use_gpu", "0", "--SequentialMatching.overlap", "8",
                "--SequentialMatching.loop_detection", "0"});
  else
    colmap.Run("matching", "exhaustive_matcher", {"--database_path", db, "--SiftMatching.use_gpu", "0"});
  fs::create_directories(ws / "sparse");
  colmap.Run("mapping", "mapper",
             {"--database_path", db, "--image_path", images.string(), "--output_path", (ws / "sparse").string()});
  Reconstruction best;
  for (const auto& e : fs::directory_iterator(ws / "sparse")) {
    if (!HasModel(e.path())) continue;
    Reconstruction m = ReadModel(e.path());
    if (m.images.size() > best.images.size()) best = std::move(m);
  }
  return best;
}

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
