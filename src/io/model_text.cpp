// COLMAP's text model format (cameras.txt, images.txt, points3D.txt). Numbers are written with
// 17 significant digits so that text and binary models hold the same doubles.
#include <iomanip>

#include "metricsfm/io/reconstruction.hpp"
#include "text_tokens.hpp"

namespace metricsfm {

using io_detail::ParseOrFail;
using io_detail::SplitWhitespace;
using io_detail::TextLines;

std::map<std::uint32_t, Camera> ReadCamerasText(std::istream& in, const std::string& name) {
  TextLines lines(in, name);
  std::map<std::uint32_t, Camera> cameras;
  std::string line;
  while (lines.NextData(line)) {
    const auto t = SplitWhitespace(line);
    if (t.size() < 4) lines.Fail("expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    Camera cam;
    cam.camera_id = ParseOrFail<std::uint32_t>(lines, t[0], "camera id");
    const auto info = FindCameraModel(t[1]);
    if (!info) lines.Fail("unknown camera model '" + std::string(t[1]) + "'");
    cam.model = info->id;
    cam.width = ParseOrFail<std::uint64_t>(lines, t[2], "width");
    cam.height = ParseOrFail<std::uint64_t>(lines, t[3], "height");
    if (static_cast<int>(t.size()) - 4 != info->num_params)
      lines.Fail("model " + std::string(info->name) + " takes " + std::to_string(info->num_params) +
                 " parameters (" + std::string(info->params) + "), found " +
                 std::to_string(t.size() - 4));
    for (std::size_t i = 4; i < t.size(); ++i)
      cam.params.push_back(ParseOrFail<double>(lines, t[i], "camera parameter"));
    if (!cameras.emplace(cam.camera_id, cam).second)
      lines.Fail("camera id " + std::to_string(cam.camera_id) + " appears twice");
  }
  return cameras;
}

std::map<std::uint32_t, Image> ReadImagesText(std::istream& in, const std::string& name) {
  TextLines lines(in, name);
  std::map<std::uint32_t, Image> images;
  std::string line;
  while (lines.NextData(line)) {
    const auto t = SplitWhitespace(line);
    if (t.size() != 10) lines.Fail("expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    Image im;
    im.image_id = ParseOrFail<std::uint32_t>(lines, t[0], "image id");
    for (int i = 0; i < 4; ++i) im.qvec[i] = ParseOrFail<double>(lines, t[1 + i], "quaternion");
    for (int i = 0; i < 3; ++i) im.tvec[i] = ParseOrFail<double>(lines, t[5 + i], "translation");
    im.camera_id = ParseOrFail<std::uint32_t>(lines, t[8], "camera id");
    im.name = std::string(t[9]);
    // The 2D points are on the very next line, empty when the image has none.
    if (!lines.NextRaw(line)) lines.Fail("file ends before the 2D points of image " + im.name);
    const auto p = SplitWhitespace(line);
    if (p.size() % 3 != 0) lines.Fail("2D points must come in triples X Y POINT3D_ID");
    im.points2D.resize(p.size() / 3);
    for (std::size_t k = 0; k < im.points2D.size(); ++k) {
      auto& pt = im.points2D[k];
      pt.xy.x() = ParseOrFail<double>(lines, p[3 * k], "2D point x");
      pt.xy.y() = ParseOrFail<double>(lines, p[3 * k + 1], "2D point y");
      const auto id = ParseOrFail<std::int64_t>(lines, p[3 * k + 2], "3D point id");
      if (id < -1) lines.Fail("3D point id below -1");
      pt.point3D_id = id == -1 ? kInvalidPoint3DId : static_cast<std::uint64_t>(id);
    }
    if (!images.emplace(im.image_id, std::move(im)).second) lines.Fail("image id appears twice");
  }
  return images;
}

std::map<std::uint64_t, Point3D> ReadPoints3DText(std::istream& in, const std::string& name) {
  TextLines lines(in, name);
  std::map<std::uint64_t, Point3D> points;
  std::string line;
  while (lines.NextData(line)) {
    const auto t = SplitWhitespace(line);
    if (t.size() < 8 || (t.size() - 8) % 2 != 0)
      lines.Fail("expected POINT3D_ID X Y Z R G B ERROR TRACK[] as pairs");
    Point3D p;
    p.point3D_id = ParseOrFail<std::uint64_t>(lines, t[0], "3D point id");
    for (int i = 0; i < 3; ++i) p.xyz[i] = ParseOrFail<double>(lines, t[1 + i], "coordinate");
    for (int i = 0; i < 3; ++i) {
      const auto c = ParseOrFail<unsigned>(lines, t[4 + i], "colour");
      if (c > 255) lines.Fail("colour above 255");
      p.rgb[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(c);
    }
    p.error = ParseOrFail<double>(lines, t[7], "error");
    for (std::size_t k = 8; k < t.size(); k += 2)
      p.track.push_back({ParseOrFail<std::uint32_t>(lines, t[k], "track image id"),
                         ParseOrFail<std::uint32_t>(lines, t[k + 1], "track 2D point index")});
    const auto id = p.point3D_id;
    if (!points.emplace(id, std::move(p)).second) lines.Fail("3D point id appears twice");
  }
  return points;
}

namespace {
void Precise(std::ostream& out) { out << std::setprecision(17); }
}  // namespace

void WriteCamerasText(const Reconstruction& model, std::ostream& out) {
  Precise(out);
  out << "# Camera list with one line of data per camera:\n"
         "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      << "# Number of cameras: " << model.cameras.size() << "\n";
  for (const auto& [id, cam] : model.cameras) {
    out << cam.camera_id << ' ' << cam.Info().name << ' ' << cam.width << ' ' << cam.height;
    for (double v : cam.params) out << ' ' << v;
    out << '\n';
  }
}

void WriteImagesText(const Reconstruction& model, std::ostream& out) {
  Precise(out);
  std::size_t obs = 0;
  for (const auto& [id, im] : model.images)
    for (const auto& p : im.points2D) obs += p.point3D_id != kInvalidPoint3DId;
  out << "# Image list with two lines of data per image:\n"
         "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
         "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      << "# Number of images: " << model.images.size() << ", mean observations per image: "
      << (model.images.empty() ? 0.0 : static_cast<double>(obs) / static_cast<double>(model.images.size()))
      << "\n";
  for (const auto& [id, im] : model.images) {
    out << im.image_id;
    for (int i = 0; i < 4; ++i) out << ' ' << im.qvec[i];
    for (int i = 0; i < 3; ++i) out << ' ' << im.tvec[i];
    out << ' ' << im.camera_id << ' ' << im.name << '\n';
    bool first = true;
    for (const auto& p : im.points2D) {
      if (!first) out << ' ';
      first = false;
      out << p.xy.x() << ' ' << p.xy.y() << ' ';
      if (p.point3D_id == kInvalidPoint3DId)
        out << -1;
      else
        out << p.point3D_id;
    }
    out << '\n';
  }
}

void WritePoints3DText(const Reconstruction& model, std::ostream& out) {
  Precise(out);
  out << "# 3D point list with one line of data per point:\n"
         "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      << "# Number of points: " << model.points3D.size() << ", mean track length: "
      << (model.points3D.empty() ? 0.0
                                 : static_cast<double>(model.NumObservations()) /
                                       static_cast<double>(model.points3D.size()))
      << "\n";
  for (const auto& [id, p] : model.points3D) {
    out << p.point3D_id << ' ' << p.xyz.x() << ' ' << p.xyz.y() << ' ' << p.xyz.z() << ' '
        << int(p.rgb[0]) << ' ' << int(p.rgb[1]) << ' ' << int(p.rgb[2]) << ' ' << p.error;
    for (const auto& el : p.track) out << ' ' << el.image_id << ' ' << el.point2D_idx;
    out << '\n';
  }
}

}  // namespace metricsfm
