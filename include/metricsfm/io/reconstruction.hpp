// A COLMAP sparse model in memory, and its .bin / .txt formats (COLMAP 3.8 "Output Format").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <limits>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "metricsfm/io/camera_models.hpp"

namespace metricsfm {

// COLMAP's invalid point3D id (written as -1 in images.txt).
constexpr std::uint64_t kInvalidPoint3DId = std::numeric_limits<std::uint64_t>::max();

struct Point2D {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  std::uint64_t point3D_id = kInvalidPoint3DId;
  bool operator==(const Point2D&) const = default;
};

struct Image {
  std::uint32_t image_id = 0;
  std::uint32_t camera_id = 0;
  std::string name;
  // World-to-camera: x_cam = R(qvec) * x_world + tvec. qvec is (w, x, y, z) as COLMAP writes it.
  Eigen::Vector4d qvec{1, 0, 0, 0};
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
  std::vector<Point2D> points2D;

  Eigen::Matrix3d RotationWorldToCamera() const;
  Eigen::Vector3d ProjectionCenter() const;  // camera centre in world coordinates
  bool operator==(const Image&) const = default;
};

struct TrackElement {
  std::uint32_t image_id = 0;
  std::uint32_t point2D_idx = 0;
  bool operator==(const TrackElement&) const = default;
};

struct Point3D {
  std::uint64_t point3D_id = 0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<std::uint8_t, 3> rgb{0, 0, 0};
  double error = -1.0;
  std::vector<TrackElement> track;
  bool operator==(const Point3D&) const = default;
};

struct Reconstruction {
  std::map<std::uint32_t, Camera> cameras;
  std::map<std::uint32_t, Image> images;
  std::map<std::uint64_t, Point3D> points3D;

  // Mean reprojection error over all track observations, in pixels (from the stored
  // geometry, not the stored per-point errors).
  double MeanReprojectionError() const;
  std::size_t NumObservations() const;
  // Consistency of ids: every image's camera exists, every track names an existing image
  // and 2D point that refers back to the point. Throws kBadInput naming `source` otherwise.
  void Validate(const std::string& source) const;

  bool operator==(const Reconstruction&) const = default;
};

enum class ModelFormat { kBinary, kText };

// Reads cameras/images/points3D from a folder; the format is taken from the files present
// (.bin preferred when both exist). Errors name the file and the byte offset or line.
Reconstruction ReadModel(const std::filesystem::path& dir);
Reconstruction ReadModel(const std::filesystem::path& dir, ModelFormat format);
// Writes into `dir` (created if missing); each file goes to a temporary name and is renamed,
// so a failed write never leaves a half model behind.
void WriteModel(const Reconstruction& model, const std::filesystem::path& dir, ModelFormat format);
// True when dir holds a complete model in either format.
bool HasModel(const std::filesystem::path& dir);

// Stream level readers and writers (used by the fuzzers and tests); `name` is used in errors.
std::map<std::uint32_t, Camera> ReadCamerasBinary(std::istream& in, const std::string& name);
std::map<std::uint32_t, Image> ReadImagesBinary(std::istream& in, const std::string& name);
std::map<std::uint64_t, Point3D> ReadPoints3DBinary(std::istream& in, const std::string& name);
std::map<std::uint32_t, Camera> ReadCamerasText(std::istream& in, const std::string& name);
std::map<std::uint32_t, Image> ReadImagesText(std::istream& in, const std::string& name);
std::map<std::uint64_t, Point3D> ReadPoints3DText(std::istream& in, const std::string& name);
void WriteCamerasBinary(const Reconstruction& model, std::ostream& out);
void WriteImagesBinary(const Reconstruction& model, std::ostream& out);
void WritePoints3DBinary(const Reconstruction& model, std::ostream& out);
void WriteCamerasText(const Reconstruction& model, std::ostream& out);
void WriteImagesText(const Reconstruction& model, std::ostream& out);
void WritePoints3DText(const Reconstruction& model, std::ostream& out);

// Quaternion (w, x, y, z) <-> rotation matrix, COLMAP's convention.
Eigen::Matrix3d QuaternionToRotation(const Eigen::Vector4d& qvec);
Eigen::Vector4d RotationToQuaternion(const Eigen::Matrix3d& R);

}  // namespace metricsfm
