#include "metricsfm/io/camera_models.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "metricsfm/error.hpp"

namespace metricsfm {
namespace {

using Id = CameraModelId;

// Parameter layouts of COLMAP 3.8, in id order.
const std::vector<CameraModelInfo> kModels = {
    {Id::kSimplePinhole, "SIMPLE_PINHOLE", "f, cx, cy", 3},
    {Id::kPinhole, "PINHOLE", "fx, fy, cx, cy", 4},
    {Id::kSimpleRadial, "SIMPLE_RADIAL", "f, cx, cy, k", 4},
    {Id::kRadial, "RADIAL", "f, cx, cy, k1, k2", 5},
    {Id::kOpenCV, "OPENCV", "fx, fy, cx, cy, k1, k2, p1, p2", 8},
    {Id::kOpenCVFisheye, "OPENCV_FISHEYE", "fx, fy, cx, cy, k1, k2, k3, k4", 8},
    {Id::kFullOpenCV, "FULL_OPENCV", "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6", 12},
    {Id::kFOV, "FOV", "fx, fy, cx, cy, omega", 5},
    {Id::kSimpleRadialFisheye, "SIMPLE_RADIAL_FISHEYE", "f, cx, cy, k", 4},
    {Id::kRadialFisheye, "RADIAL_FISHEYE", "f, cx, cy, k1, k2", 5},
    {Id::kThinPrismFisheye, "THIN_PRISM_FISHEYE",
     "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1", 12},
};

bool SingleFocal(Id m) {
  return m == Id::kSimplePinhole || m == Id::kSimpleRadial || m == Id::kRadial ||
         m == Id::kSimpleRadialFisheye || m == Id::kRadialFisheye;
}

// Offset of the first distortion parameter.
int ExtraOffset(Id m) { return SingleFocal(m) ? 3 : 4; }

// Equidistant fisheye mapping of COLMAP: (u, v) -> (u, v) * theta / r with theta = atan(r),
// followed by a polynomial in theta. `poly` returns theta_d / theta.
template <typename Poly>
Eigen::Vector2d FisheyeDistort(const Eigen::Vector2d& uv, Poly poly) {
  const double r = uv.norm();
  if (r < std::numeric_limits<double>::epsilon()) return uv;
  const double theta = std::atan(r);
  const double theta_d = theta * poly(theta * theta);
  return uv * (theta_d / r);
}

}  // namespace

const std::vector<CameraModelInfo>& CameraModels() { return kModels; }

std::optional<CameraModelInfo> FindCameraModel(int id) {
  if (id < 0 || id >= static_cast<int>(kModels.size())) return std::nullopt;
  return kModels[static_cast<std::size_t>(id)];
}

std::optional<CameraModelInfo> FindCameraModel(std::string_view name) {
  for (const auto& m : kModels)
    if (m.name == name) return m;
  return std::nullopt;
}

Eigen::Vector2d DistortNormalized(CameraModelId model, const double* p,
                                  const Eigen::Vector2d& uv) {
  const double* e = p + ExtraOffset(model);
  const double u = uv.x(), v = uv.y();
  const double u2 = u * u, v2 = v * v, uvp = u * v, r2 = u2 + v2;
  switch (model) {
    case Id::kSimplePinhole:
    case Id::kPinhole:
      return uv;
    case Id::kSimpleRadial:
      return uv * (1.0 + e[0] * r2);
    case Id::kRadial:
      return uv * (1.0 + e[0] * r2 + e[1] * r2 * r2);
    case Id::kOpenCV: {
      const double radial = e[0] * r2 + e[1] * r2 * r2;
      return {u + u * radial + 2.0 * e[2] * uvp + e[3] * (r2 + 2.0 * u2),
              v + v * radial + 2.0 * e[3] * uvp + e[2] * (r2 + 2.0 * v2)};
    }
    case Id::kFullOpenCV: {
      const double r4 = r2 * r2, r6 = r4 * r2;
      const double radial = (1.0 + e[0] * r2 + e[1] * r4 + e[4] * r6) /
                            (1.0 + e[5] * r2 + e[6] * r4 + e[7] * r6);
      return {u * radial + 2.0 * e[2] * uvp + e[3] * (r2 + 2.0 * u2),
              v * radial + 2.0 * e[3] * uvp + e[2] * (r2 + 2.0 * v2)};
    }
    case Id::kOpenCVFisheye:
      return FisheyeDistort(uv, [e](double t2) {
        return 1.0 + t2 * (e[0] + t2 * (e[1] + t2 * (e[2] + t2 * e[3])));
      });
    case Id::kSimpleRadialFisheye:
      return FisheyeDistort(uv, [e](double t2) { return 1.0 + e[0] * t2; });
    case Id::kRadialFisheye:
      return FisheyeDistort(uv, [e](double t2) { return 1.0 + t2 * (e[0] + e[1] * t2); });
    case Id::kThinPrismFisheye: {
      // Fisheye mapping first, then OpenCV-style radial, tangential and thin-prism terms.
      const Eigen::Vector2d f = FisheyeDistort(uv, [](double) { return 1.0; });
      const double fu = f.x(), fv = f.y();
      const double fr2 = fu * fu + fv * fv, fr4 = fr2 * fr2;
      const double radial = e[0] * fr2 + e[1] * fr4 + e[4] * fr4 * fr2 + e[5] * fr4 * fr4;
      return {fu + fu * radial + 2.0 * e[2] * fu * fv + e[3] * (fr2 + 2.0 * fu * fu) + e[6] * fr2,
              fv + fv * radial + 2.0 * e[3] * fu * fv + e[2] * (fr2 + 2.0 * fv * fv) + e[7] * fr2};
    }
    case Id::kFOV: {
      const double omega = e[0];
      const double r = std::sqrt(r2);
      if (omega == 0.0) return uv;
      const double tan_half = 2.0 * std::tan(omega / 2.0);
      // Small radius: the factor tends to tan_half / omega.
      const double factor = r < 1e-8 ? tan_half / omega : std::atan(r * tan_half) / (r * omega);
      return uv * factor;
    }
  }
  throw Error(ErrorKind::kInternal, "unknown camera model");
}

Eigen::Vector2d UndistortNormalized(CameraModelId model, const double* p,
                                    const Eigen::Vector2d& distorted) {
  if (model == Id::kSimplePinhole || model == Id::kPinhole) return distorted;
  if (model == Id::kFOV) {
    const double omega = p[ExtraOffset(model)];
    const double r = distorted.norm();
    if (omega == 0.0) return distorted;
    const double tan_half = 2.0 * std::tan(omega / 2.0);
    const double factor = r < 1e-8 ? omega / tan_half : std::tan(r * omega) / (r * tan_half);
    return distorted * factor;
  }
  // Newton's method on distort(x) = distorted with a central-difference Jacobian, as COLMAP
  // does for models without a closed-form inverse.
  Eigen::Vector2d x = distorted;
  for (int iter = 0; iter < 100; ++iter) {
    const Eigen::Vector2d residual = DistortNormalized(model, p, x) - distorted;
    if (residual.squaredNorm() < 1e-30) break;
    Eigen::Matrix2d J;
    for (int k = 0; k < 2; ++k) {
      const double h = std::max(1e-10, std::abs(x[k]) * 1e-6);
      Eigen::Vector2d xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      J.col(k) = (DistortNormalized(model, p, xp) - DistortNormalized(model, p, xm)) / (2 * h);
    }
    const Eigen::Vector2d step = J.partialPivLu().solve(residual);
    x -= step;
    if (!x.allFinite()) return distorted;
    if (step.squaredNorm() < 1e-30) break;
  }
  return x;
}

int Camera::NumParams() const { return Info().num_params; }

const CameraModelInfo& Camera::Info() const {
  const int id = static_cast<int>(model);
  if (id < 0 || id >= static_cast<int>(kModels.size()))
    throw Error(ErrorKind::kInternal, "camera " + std::to_string(camera_id) + ": invalid model id");
  return kModels[static_cast<std::size_t>(id)];
}

bool Camera::ParamsValid() const {
  if (static_cast<int>(params.size()) != NumParams()) return false;
  for (double v : params)
    if (!std::isfinite(v)) return false;
  return true;
}

double Camera::MeanFocalLength() const {
  return SingleFocal(model) ? params[0] : 0.5 * (params[0] + params[1]);
}

Eigen::Vector2d Camera::PrincipalPoint() const {
  return SingleFocal(model) ? Eigen::Vector2d(params[1], params[2])
                            : Eigen::Vector2d(params[2], params[3]);
}

std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& X) const {
  if (!(X.z() > 0)) return std::nullopt;
  const Eigen::Vector2d d = DistortNormalized(model, params.data(), X.hnormalized());
  const double fx = params[0], fy = SingleFocal(model) ? params[0] : params[1];
  return Eigen::Vector2d(fx * d.x(), fy * d.y()) + PrincipalPoint();
}

Eigen::Vector3d Camera::Unproject(const Eigen::Vector2d& pixel) const {
  const double fx = params[0], fy = SingleFocal(model) ? params[0] : params[1];
  const Eigen::Vector2d c = PrincipalPoint();
  const Eigen::Vector2d d((pixel.x() - c.x()) / fx, (pixel.y() - c.y()) / fy);
  return UndistortNormalized(model, params.data(), d).homogeneous();
}

Camera MakeCamera(CameraModelId model, std::uint64_t width, std::uint64_t height, double focal) {
  Camera cam;
  cam.model = model;
  cam.width = width;
  cam.height = height;
  const auto info = FindCameraModel(static_cast<int>(model));
  if (!info) throw Error(ErrorKind::kInternal, "MakeCamera: unknown model");
  cam.params.assign(static_cast<std::size_t>(info->num_params), 0.0);
  const double cx = static_cast<double>(width) / 2.0, cy = static_cast<double>(height) / 2.0;
  if (SingleFocal(model)) {
    cam.params[0] = focal;
    cam.params[1] = cx;
    cam.params[2] = cy;
  } else {
    cam.params[0] = cam.params[1] = focal;
    cam.params[2] = cx;
    cam.params[3] = cy;
  }
  return cam;
}

}  // namespace metricsfm
