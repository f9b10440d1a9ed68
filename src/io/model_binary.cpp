// COLMAP's binary model format (cameras.bin, images.bin, points3D.bin), little endian.
#include <cmath>

#include "binary_stream.hpp"
#include "metricsfm/io/reconstruction.hpp"

namespace metricsfm {

using io_detail::BinaryReader;
using io_detail::WriteBinary;

std::map<std::uint32_t, Camera> ReadCamerasBinary(std::istream& in, const std::string& name) {
  BinaryReader r(in, name);
  std::map<std::uint32_t, Camera> cameras;
  const auto n = r.Read<std::uint64_t>("the camera count");
  r.CheckCount(n, 4 + 4 + 8 + 8 + 3 * 8, "cameras");
  for (std::uint64_t i = 0; i < n; ++i) {
    Camera cam;
    cam.camera_id = r.Read<std::uint32_t>("a camera id");
    const auto model_id = r.Read<std::int32_t>("a camera model id");
    const auto info = FindCameraModel(model_id);
    if (!info) r.Fail("unknown camera model id " + std::to_string(model_id));
    cam.model = info->id;
    cam.width = r.Read<std::uint64_t>("a camera width");
    cam.height = r.Read<std::uint64_t>("a camera height");
    cam.params.resize(static_cast<std::size_t>(info->num_params));
    r.ReadBytes(cam.params.data(), cam.params.size() * sizeof(double), "camera parameters");
    for (double v : cam.params)
      if (!std::isfinite(v)) r.Fail("camera " + std::to_string(cam.camera_id) + " has a NaN or infinite parameter");
    if (!cameras.emplace(cam.camera_id, cam).second)
      r.Fail("camera id " + std::to_string(cam.camera_id) + " appears twice");
  }
  return cameras;
}

std::map<std::uint32_t, Image> ReadImagesBinary(std::istream& in, const std::string& name) {
  BinaryReader r(in, name);
  std::map<std::uint32_t, Image> images;
  const auto n = r.Read<std::uint64_t>("the image count");
  r.CheckCount(n, 4 + 7 * 8 + 4 + 1 + 8, "images");
  for (std::uint64_t i = 0; i < n; ++i) {
    Image im;
    im.image_id = r.Read<std::uint32_t>("an image id");
    r.ReadBytes(im.qvec.data(), 4 * sizeof(double), "an image rotation");
    r.ReadBytes(im.tvec.data(), 3 * sizeof(double), "an image translation");
    if (!im.qvec.allFinite() || !im.tvec.allFinite())
      r.Fail("image " + std::to_string(im.image_id) + " has a NaN or infinite pose");
    im.camera_id = r.Read<std::uint32_t>("an image's camera id");
    im.name = r.ReadCString("an image name");
    const auto np = r.Read<std::uint64_t>("a 2D point count");
    r.CheckCount(np, 24, "2D points");
    im.points2D.resize(np);
    for (auto& p : im.points2D) {
      r.ReadBytes(p.xy.data(), 2 * sizeof(double), "a 2D point");
      p.point3D_id = r.Read<std::uint64_t>("a 2D point's 3D point id");
    }
    if (!images.emplace(im.image_id, std::move(im)).second)
      r.Fail("image id appears twice");
  }
  return images;
}

std::map<std::uint64_t, Point3D> ReadPoints3DBinary(std::istream& in, const std::string& name) {
  BinaryReader r(in, name);
  std::map<std::uint64_t, Point3D> points;
  const auto n = r.Read<std::uint64_t>("the 3D point count");
  r.CheckCount(n, 8 + 24 + 3 + 8 + 8, "3D points");
  for (std::uint64_t i = 0; i < n; ++i) {
    Point3D p;
    p.point3D_id = r.Read<std::uint64_t>("a 3D point id");
    r.ReadBytes(p.xyz.data(), 3 * sizeof(double), "a 3D point position");
    if (!p.xyz.allFinite()) r.Fail("3D point " + std::to_string(p.point3D_id) + " has a NaN or infinite position");
    r.ReadBytes(p.rgb.data(), 3, "a 3D point colour");
    p.error = r.Read<double>("a 3D point error");
    const auto nt = r.Read<std::uint64_t>("a track length");
    r.CheckCount(nt, 8, "track elements");
    p.track.resize(nt);
    for (auto& el : p.track) {
      el.image_id = r.Read<std::uint32_t>("a track image id");
      el.point2D_idx = r.Read<std::uint32_t>("a track 2D point index");
    }
    const auto id = p.point3D_id;
    if (!points.emplace(id, std::move(p)).second)
      r.Fail("3D point id " + std::to_string(id) + " appears twice");
  }
  return points;
}

void WriteCamerasBinary(const Reconstruction& model, std::ostream& out) {
  WriteBinary<std::uint64_t>(out, model.cameras.size());
  for (const auto& [id, cam] : model.cameras) {
    WriteBinary<std::uint32_t>(out, cam.camera_id);
    WriteBinary<std::int32_t>(out, static_cast<std::int32_t>(cam.model));
    WriteBinary<std::uint64_t>(out, cam.width);
    WriteBinary<std::uint64_t>(out, cam.height);
    out.write(reinterpret_cast<const char*>(cam.params.data()),
              static_cast<std::streamsize>(cam.params.size() * sizeof(double)));
  }
}

void WriteImagesBinary(const Reconstruction& model, std::ostream& out) {
  WriteBinary<std::uint64_t>(out, model.images.size());
  for (const auto& [id, im] : model.images) {
    WriteBinary<std::uint32_t>(out, im.image_id);
    out.write(reinterpret_cast<const char*>(im.qvec.data()), 4 * sizeof(double));
    out.write(reinterpret_cast<const char*>(im.tvec.data()), 3 * sizeof(double));
    WriteBinary<std::uint32_t>(out, im.camera_id);
    out.write(im.name.c_str(), static_cast<std::streamsize>(im.name.size() + 1));
    WriteBinary<std::uint64_t>(out, im.points2D.size());
    for (const auto& p : im.points2D) {
      out.write(reinterpret_cast<const char*>(p.xy.data()), 2 * sizeof(double));
      WriteBinary<std::uint64_t>(out, p.point3D_id);
    }
  }
}

void WritePoints3DBinary(const Reconstruction& model, std::ostream& out) {
  WriteBinary<std::uint64_t>(out, model.points3D.size());
  for (const auto& [id, p] : model.points3D) {
    WriteBinary<std::uint64_t>(out, p.point3D_id);
    out.write(reinterpret_cast<const char*>(p.xyz.data()), 3 * sizeof(double));
    out.write(reinterpret_cast<const char*>(p.rgb.data()), 3);
    WriteBinary<double>(out, p.error);
    WriteBinary<std::uint64_t>(out, p.track.size());
    for (const auto& el : p.track) {
      WriteBinary<std::uint32_t>(out, el.image_id);
      WriteBinary<std::uint32_t>(out, el.point2D_idx);
    }
  }
}

}  // namespace metricsfm
