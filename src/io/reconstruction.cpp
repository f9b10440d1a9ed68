// COLMAP sparse model: geometry helpers and validation. The formats are in model_binary.cpp
// and model_text.cpp; this file picks between them and writes atomically.
#include "metricsfm/io/reconstruction.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"

namespace fs = std::filesystem;

namespace metricsfm {

Eigen::Matrix3d QuaternionToRotation(const Eigen::Vector4d& q) {
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  return quat.normalized().toRotationMatrix();
}

Eigen::Vector4d RotationToQuaternion(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  // COLMAP keeps w >= 0 only by convention of its estimators; either sign is the same rotation.
  return {q.w(), q.x(), q.y(), q.z()};
}

Eigen::Matrix3d Image::RotationWorldToCamera() const { return QuaternionToRotation(qvec); }

Eigen::Vector3d Image::ProjectionCenter() const {
  return -RotationWorldToCamera().transpose() * tvec;
}

std::size_t Reconstruction::NumObservations() const {
  std::size_t n = 0;
  for (const auto& [id, p] : points3D) n += p.track.size();
  return n;
}

double Reconstruction::MeanReprojectionError() const {
  double sum = 0;
  std::size_t n = 0;
  for (const auto& [id, p] : points3D) {
    for (const auto& el : p.track) {
      const auto im = images.find(el.image_id);
      if (im == images.end() || el.point2D_idx >= im->second.points2D.size()) continue;
      const auto cam = cameras.find(im->second.camera_id);
      if (cam == cameras.end()) continue;
      const Eigen::Vector3d Xc = im->second.RotationWorldToCamera() * p.xyz + im->second.tvec;
      const auto px = cam->second.Project(Xc);
      if (!px) continue;
      sum += (*px - im->second.points2D[el.point2D_idx].xy).norm();
      ++n;
    }
  }
  return n == 0 ? 0.0 : sum / static_cast<double>(n);
}

void Reconstruction::Validate(const std::string& source) const {
  for (const auto& [id, cam] : cameras)
    if (!cam.ParamsValid())
      ThrowBadInput(source, "camera " + std::to_string(id),
                    "parameters do not fit model " + std::string(cam.Info().name));
  for (const auto& [id, im] : images)
    if (!cameras.count(im.camera_id))
      ThrowBadInput(source, "image " + std::to_string(id),
                    "refers to missing camera " + std::to_string(im.camera_id));
  for (const auto& [id, p] : points3D) {
    for (const auto& el : p.track) {
      const auto im = images.find(el.image_id);
      if (im == images.end())
        ThrowBadInput(source, "point3D " + std::to_string(id),
                      "track refers to missing image " + std::to_string(el.image_id));
      if (el.point2D_idx >= im->second.points2D.size())
        ThrowBadInput(source, "point3D " + std::to_string(id),
                      "track refers to point2D " + std::to_string(el.point2D_idx) +
                          " beyond image " + std::to_string(el.image_id) + "'s " +
                          std::to_string(im->second.points2D.size()));
    }
  }
}

namespace {

const char* kNames[] = {"cameras", "images", "points3D"};

fs::path ModelFile(const fs::path& dir, int which, ModelFormat f) {
  return dir / (std::string(kNames[which]) + (f == ModelFormat::kBinary ? ".bin" : ".txt"));
}

bool HasModelIn(const fs::path& dir, ModelFormat f) {
  for (int i = 0; i < 3; ++i)
    if (!fs::is_regular_file(ModelFile(dir, i, f))) return false;
  return true;
}

std::ifstream OpenForReading(const fs::path& path, bool binary) {
  std::ifstream in(path, binary ? std::ios::binary : std::ios::in);
  if (!in) ThrowBadInput(path.string(), "", "cannot open for reading");
  return in;
}

}  // namespace

bool HasModel(const fs::path& dir) {
  return HasModelIn(dir, ModelFormat::kBinary) || HasModelIn(dir, ModelFormat::kText);
}

Reconstruction ReadModel(const fs::path& dir) {
  if (HasModelIn(dir, ModelFormat::kBinary)) return ReadModel(dir, ModelFormat::kBinary);
  if (HasModelIn(dir, ModelFormat::kText)) return ReadModel(dir, ModelFormat::kText);
  ThrowBadInput(dir.string(), "",
                "not a COLMAP model: expected cameras, images and points3D as .bin or .txt");
}

Reconstruction ReadModel(const fs::path& dir, ModelFormat f) {
  const bool bin = f == ModelFormat::kBinary;
  Reconstruction model;
  {
    const auto p = ModelFile(dir, 0, f);
    auto in = OpenForReading(p, bin);
    model.cameras = bin ? ReadCamerasBinary(in, p.string()) : ReadCamerasText(in, p.string());
  }
  {
    const auto p = ModelFile(dir, 1, f);
    auto in = OpenForReading(p, bin);
    model.images = bin ? ReadImagesBinary(in, p.string()) : ReadImagesText(in, p.string());
  }
  {
    const auto p = ModelFile(dir, 2, f);
    auto in = OpenForReading(p, bin);
    model.points3D = bin ? ReadPoints3DBinary(in, p.string()) : ReadPoints3DText(in, p.string());
  }
  model.Validate(dir.string());
  return model;
}

void WriteModel(const Reconstruction& model, const fs::path& dir, ModelFormat f) {
  fs::create_directories(dir);
  const bool bin = f == ModelFormat::kBinary;
  using Writer = void (*)(const Reconstruction&, std::ostream&);
  const Writer writers[2][3] = {
      {WriteCamerasBinary, WriteImagesBinary, WritePoints3DBinary},
      {WriteCamerasText, WriteImagesText, WritePoints3DText},
  };
  for (int i = 0; i < 3; ++i)
    WriteFileAtomically(
        ModelFile(dir, i, f), [&](std::ofstream& out) { writers[bin ? 0 : 1][i](model, out); },
        bin);
}

}  // namespace metricsfm
