// Writes a small valid example of every format the fuzzers read, as their starting corpus.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "metricsfm/io.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

Reconstruction SmallModel() {
  Reconstruction m;
  Camera c = MakeCamera(CameraModelId::kOpenCV, 640, 480, 500);
  c.camera_id = 1;
  c.params[4] = -0.1;
  m.cameras[1] = c;
  for (std::uint32_t i = 1; i <= 2; ++i) {
    Image im;
    im.image_id = i;
    im.camera_id = 1;
    im.name = "img" + std::to_string(i) + ".jpg";
    im.tvec = {0.1 * i, 0, 0};
    im.points2D = {{Eigen::Vector2d(10, 20), 1}, {Eigen::Vector2d(30, 40), kInvalidPoint3DId}};
    m.images[i] = im;
  }
  Point3D p;
  p.point3D_id = 1;
  p.xyz = {0.5, 0.25, 3};
  p.track = {{1, 0}, {2, 0}};
  m.points3D[1] = p;
  return m;
}

void Save(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << s;
}

template <typename F>
std::string Bytes(F f) {
  std::ostringstream out;
  f(out);
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seeds OUTDIR\n";
    return 2;
  }
  const fs::path out = argv[1];
  const Reconstruction m = SmallModel();
  Save(out / "cameras_bin/seed", Bytes([&](std::ostream& o) { WriteCamerasBinary(m, o); }));
  Save(out / "images_bin/seed", Bytes([&](std::ostream& o) { WriteImagesBinary(m, o); }));
  Save(out / "points3d_bin/seed", Bytes([&](std::ostream& o) { WritePoints3DBinary(m, o); }));
  Save(out / "model_text/cameras", "\0" + Bytes([&](std::ostream& o) { WriteCamerasText(m, o); }));
  Save(out / "model_text/images", "\1" + Bytes([&](std::ostream& o) { WriteImagesText(m, o); }));
  Save(out / "model_text/points", "\2" + Bytes([&](std::ostream& o) { WritePoints3DText(m, o); }));
  PointCloud c;
  c.positions = {{0, 0, 0}, {1, 2, 3}};
  c.normals = {{0, 0, 1}, {1, 0, 0}};
  c.colors = {{255, 0, 0}, {0, 255, 0}};
  c.fields = {{"intensity", PlyType::kUInt16, {1, 2}}};
  Save(out / "ply/ascii", Bytes([&](std::ostream& o) { WritePly(c, o, PlyFormat::kAscii); }));
  Save(out / "ply/le", Bytes([&](std::ostream& o) { WritePly(c, o, PlyFormat::kBinaryLittleEndian); }));
  Save(out / "ply/be", Bytes([&](std::ostream& o) { WritePly(c, o, PlyFormat::kBinaryBigEndian); }));
  fs::create_directories(out / "xyz");
  WriteXyz(c, out / "xyz/seed.xyz");
  fs::create_directories(out / "pcd");
  WritePcd(c, out / "pcd/seed.pcd");
  fs::create_directories(out / "database");
  {
    Database db(out / "database/seed.db");
    db.WriteCamera({m.cameras.at(1), false});
    DatabaseImage a, b;
    a.name = "a";
    a.camera_id = 1;
    b.name = "b";
    b.camera_id = 1;
    db.WriteImage(a);
    db.WriteImage(b);
    db.WriteKeypoints(1, {4, {1, 2, 3, 4}});
    db.WriteDescriptors(1, {128, std::vector<std::uint8_t>(128, 7)});
    db.WriteMatches(1, 2, {{0, 0}});
    TwoViewGeometry g;
    g.inlier_matches = {{0, 0}};
    db.WriteTwoViewGeometry(1, 2, g);
  }
  std::cout << "seeds written to " << out << "\n";
  return 0;
}
