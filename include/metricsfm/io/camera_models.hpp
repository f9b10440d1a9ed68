// COLMAP 3.8 camera models: ids, names, parameter layouts, and projection between camera
// coordinates and pixels. Pixel convention is COLMAP's: the centre of the top-left pixel is
// (0.5, 0.5). Distortion follows COLMAP's definitions (src/base/camera_models.h) so that
// parameters estimated by `colmap mapper` mean the same here.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace metricsfm {

enum class CameraModelId : int {
  kSimplePinhole = 0,
  kPinhole = 1,
  kSimpleRadial = 2,
  kRadial = 3,
  kOpenCV = 4,
  kOpenCVFisheye = 5,
  kFullOpenCV = 6,
  kFOV = 7,
  kSimpleRadialFisheye = 8,
  kRadialFisheye = 9,
  kThinPrismFisheye = 10,
};

struct CameraModelInfo {
  CameraModelId id;
  std::string_view name;          // as in cameras.txt, e.g. "SIMPLE_RADIAL"
  std::string_view params;        // comma-separated parameter names, e.g. "f, cx, cy, k"
  int num_params;
};

// All models, in id order.
const std::vector<CameraModelInfo>& CameraModels();
// Lookups; nullopt when unknown.
std::optional<CameraModelInfo> FindCameraModel(int id);
std::optional<CameraModelInfo> FindCameraModel(std::string_view name);

struct Camera {
  std::uint32_t camera_id = 0;
  CameraModelId model = CameraModelId::kPinhole;
  std::uint64_t width = 0;
  std::uint64_t height = 0;
  std::vector<double> params;

  int NumParams() const;
  const CameraModelInfo& Info() const;
  bool ParamsValid() const;  // count matches the model and all are finite

  // Camera coordinates (z forward) to pixel; nullopt behind the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_cam) const;
  // Pixel to a ray (x, y, 1) in normalised camera coordinates (undistorted).
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const;

  double MeanFocalLength() const;
  Eigen::Vector2d PrincipalPoint() const;

  bool operator==(const Camera&) const = default;
};

// Distortion on normalised coordinates, exactly as COLMAP defines it per model.
Eigen::Vector2d DistortNormalized(CameraModelId model, const double* params,
                                  const Eigen::Vector2d& undistorted);
Eigen::Vector2d UndistortNormalized(CameraModelId model, const double* params,
                                    const Eigen::Vector2d& distorted);

// Camera with the pinhole parameters a model of `model` would start from (COLMAP's
// InitializeWithFocalLength): focal length f, principal point at the image centre, no distortion.
Camera MakeCamera(CameraModelId model, std::uint64_t width, std::uint64_t height, double focal);

}  // namespace metricsfm
