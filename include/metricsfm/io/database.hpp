// The COLMAP 3.8 feature database (SQLite), with COLMAP's exact schema, so that `colmap
// exhaustive_matcher`, `colmap mapper` and our own stages read and write the same file.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "metricsfm/io/camera_models.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace metricsfm {

// COLMAP encodes an unordered image pair as one integer: id1 * 2147483647 + id2, id1 < id2.
constexpr std::uint64_t kMaxNumImages = 2147483647;
std::uint64_t ImagePairToPairId(std::uint32_t image_id1, std::uint32_t image_id2);
std::pair<std::uint32_t, std::uint32_t> PairIdToImagePair(std::uint64_t pair_id);

struct DatabaseCamera {
  Camera camera;
  bool prior_focal_length = false;  // true when the focal length came from EXIF or the user
};

struct DatabaseImage {
  std::uint32_t image_id = 0;
  std::string name;
  std::uint32_t camera_id = 0;
  // Pose priors (COLMAP 3.8 columns prior_q*, prior_t*); NaN when unknown.
  Eigen::Vector4d prior_qvec = Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d prior_tvec = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

// N x 4 (x, y, scale, orientation) or N x 6 (x, y, a11, a12, a21, a22), row-major float32,
// in COLMAP's pixel convention (centre of the top-left pixel at 0.5, 0.5).
struct Keypoints {
  int cols = 4;
  std::vector<float> data;
  std::size_t size() const { return cols == 0 ? 0 : data.size() / static_cast<std::size_t>(cols); }
};

// N x 128 uint8 SIFT descriptors, row-major.
struct Descriptors {
  int cols = 128;
  std::vector<std::uint8_t> data;
  std::size_t size() const { return cols == 0 ? 0 : data.size() / static_cast<std::size_t>(cols); }
};

using FeatureMatches = std::vector<std::array<std::uint32_t, 2>>;  // (idx in image1, idx in image2)

// COLMAP's TwoViewGeometry::ConfigurationType.
enum class TwoViewConfig : int {
  kUndefined = 0,
  kDegenerate = 1,
  kCalibrated = 2,
  kUncalibrated = 3,
  kPlanar = 4,
  kPanoramic = 5,
  kPlanarOrPanoramic = 6,
  kWatermark = 7,
  kMultiple = 8,
};

struct TwoViewGeometry {
  TwoViewConfig config = TwoViewConfig::kUndefined;
  FeatureMatches inlier_matches;
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Vector4d qvec{1, 0, 0, 0};
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
};

class Database {
 public:
  // Opens or creates the file and creates COLMAP's tables when missing.
  explicit Database(const std::filesystem::path& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  const std::filesystem::path& path() const { return path_; }

  // Transactions batch many writes into one fsync.
  void BeginTransaction();
  void Commit();
  void Rollback();

  // Cameras. camera_id 0 asks SQLite for a new id, which is returned.
  std::uint32_t WriteCamera(const DatabaseCamera& camera);
  std::vector<DatabaseCamera> ReadCameras() const;

  std::uint32_t WriteImage(const DatabaseImage& image);
  std::vector<DatabaseImage> ReadImages() const;
  std::optional<DatabaseImage> FindImage(const std::string& name) const;

  void WriteKeypoints(std::uint32_t image_id, const Keypoints& keypoints);
  Keypoints ReadKeypoints(std::uint32_t image_id) const;
  void WriteDescriptors(std::uint32_t image_id, const Descriptors& descriptors);
  Descriptors ReadDescriptors(std::uint32_t image_id) const;

  // Matches are stored for image_id1 < image_id2; a reversed pair is swapped on the way in
  // and out, as COLMAP does.
  void WriteMatches(std::uint32_t image_id1, std::uint32_t image_id2, const FeatureMatches& m);
  FeatureMatches ReadMatches(std::uint32_t image_id1, std::uint32_t image_id2) const;
  void WriteTwoViewGeometry(std::uint32_t image_id1, std::uint32_t image_id2,
                            const TwoViewGeometry& geometry);
  std::optional<TwoViewGeometry> ReadTwoViewGeometry(std::uint32_t image_id1,
                                                     std::uint32_t image_id2) const;
  // Pair ids with matches / with verified geometries, and their row counts.
  std::vector<std::pair<std::uint64_t, std::size_t>> MatchPairs() const;
  std::vector<std::pair<std::uint64_t, std::size_t>> TwoViewGeometryPairs() const;

  std::size_t NumRows(const std::string& table) const;
  // Removes all matches and verified geometries (before re-matching).
  void ClearMatches();

 private:
  sqlite3_stmt* Prepare(const std::string& sql) const;
  [[noreturn]] void Fail(const std::string& what) const;

  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

}  // namespace metricsfm
