#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;

namespace {

// A consistent random model: two cameras, a few images, points with tracks that refer back.
Reconstruction RandomModel(unsigned seed, int num_images = 4, int num_points = 50) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Reconstruction m;
  Camera c1 = MakeCamera(CameraModelId::kSimpleRadial, 800, 600, 612.345678901234);
  c1.camera_id = 1;
  c1.params[3] = -0.0123456789012345;
  Camera c2 = MakeCamera(CameraModelId::kThinPrismFisheye, 1920, 1080, 1000.1);
  c2.camera_id = 7;
  for (std::size_t i = 4; i < c2.params.size(); ++i) c2.params[i] = u(rng) * 1e-3;
  m.cameras[1] = c1;
  m.cameras[7] = c2;
  for (int i = 1; i <= num_images; ++i) {
    Image im;
    im.image_id = static_cast<std::uint32_t>(i * 3);
    im.camera_id = i % 2 ? 1 : 7;
    im.name = "dir/img_" + std::to_string(i) + ".jpg";
    im.qvec = Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized();
    im.tvec = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 10;
    m.images[im.image_id] = im;
  }
  for (int k = 0; k < num_points; ++k) {
    Point3D p;
    p.point3D_id = static_cast<std::uint64_t>(k) + 100;
    p.xyz = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 5;
    p.rgb = {static_cast<std::uint8_t>(k), 200, static_cast<std::uint8_t>(255 - k)};
    p.error = std::abs(u(rng));
    for (auto& [id, im] : m.images) {
      if (u(rng) < 0) continue;
      p.track.push_back({id, static_cast<std::uint32_t>(im.points2D.size())});
      im.points2D.push_back({Eigen::Vector2d(u(rng) * 400 + 400, u(rng) * 300 + 300), p.point3D_id});
    }
    m.points3D[p.point3D_id] = p;
  }
  // Unmatched 2D points carry the invalid id.
  m.images.begin()->second.points2D.push_back({Eigen::Vector2d(1.5, 2.5), kInvalidPoint3DId});
  return m;
}

std::string Bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void WriteBytes(const std::filesystem::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

std::string ErrorOf(const std::function<void()>& f) { return test::ErrorMessage(f); }

}  // namespace

TEST(ModelIO, BinaryRoundTripIsExact) {
  test::TempDir dir;
  const Reconstruction m = RandomModel(1);
  WriteModel(m, dir.path(), ModelFormat::kBinary);
  EXPECT_EQ(ReadModel(dir.path(), ModelFormat::kBinary), m);
}

TEST(ModelIO, TextRoundTripIsExact) {
  test::TempDir dir;
  const Reconstruction m = RandomModel(2);
  WriteModel(m, dir.path(), ModelFormat::kText);
  EXPECT_EQ(ReadModel(dir.path(), ModelFormat::kText), m) << "17 digits must carry every double";
}

TEST(ModelIO, BinaryTextBinaryIsByteIdentical) {
  test::TempDir dir;
  const Reconstruction m = RandomModel(3);
  WriteModel(m, dir / "a", ModelFormat::kBinary);
  WriteModel(ReadModel(dir / "a"), dir / "t", ModelFormat::kText);
  WriteModel(ReadModel(dir / "t"), dir / "b", ModelFormat::kBinary);
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin"})
    EXPECT_EQ(Bytes(dir / "a" / f), Bytes(dir / "b" / f)) << f;
}

TEST(ModelIO, BinaryLayoutMatchesCOLMAP) {
  // cameras.bin of one SIMPLE_PINHOLE camera: u64 count, u32 id, i32 model, u64 w, u64 h, 3 doubles.
  Reconstruction m;
  Camera c = MakeCamera(CameraModelId::kSimplePinhole, 640, 480, 500);
  c.camera_id = 5;
  m.cameras[5] = c;
  std::ostringstream out;
  WriteCamerasBinary(m, out);
  EXPECT_EQ(out.str().size(), 8u + 4 + 4 + 8 + 8 + 3 * 8);
  std::istringstream in(out.str());
  const auto back = ReadCamerasBinary(in, "mem");
  EXPECT_EQ(back.at(5), c);
}

TEST(ModelIO, TextHeaderAndInvalidIdAsCOLMAPWritesThem) {
  const Reconstruction m = RandomModel(4, 2, 3);
  std::ostringstream images;
  WriteImagesText(m, images);
  EXPECT_EQ(images.str().rfind("# Image list with two lines of data per image:\n", 0), 0u);
  EXPECT_NE(images.str().find(" 1.5 2.5 -1"), std::string::npos);
  std::ostringstream cams;
  WriteCamerasText(m, cams);
  EXPECT_NE(cams.str().find("1 SIMPLE_RADIAL 800 600 612.34567890123401"), std::string::npos) << cams.str();
}

TEST(ModelIO, ImageWithoutPointsHasAnEmptyLine) {
  Reconstruction m;
  m.cameras[1] = MakeCamera(CameraModelId::kPinhole, 4, 4, 2);
  m.cameras[1].camera_id = 1;
  Image a, b;
  a.image_id = 1; a.camera_id = 1; a.name = "a.png";
  b.image_id = 2; b.camera_id = 1; b.name = "b.png";
  m.images[1] = a;
  m.images[2] = b;
  std::ostringstream out;
  WriteImagesText(m, out);
  std::istringstream in(out.str());
  const auto back = ReadImagesText(in, "mem");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back.at(2).name, "b.png");
}

TEST(ModelIO, ProjectionCenterAndReprojection) {
  Reconstruction m;
  Camera c = MakeCamera(CameraModelId::kPinhole, 100, 100, 50);
  c.camera_id = 1;
  m.cameras[1] = c;
  Image im;
  im.image_id = 1;
  im.camera_id = 1;
  im.name = "x";
  im.tvec = {0, 0, 2};  // camera at z = -2 looking along +z
  Point3D p;
  p.point3D_id = 1;
  p.xyz = {0.4, 0, 0};  // projects to (50 + 50 * 0.2, 50) = (60, 50)
  p.track = {{1, 0}};
  im.points2D = {{Eigen::Vector2d(61, 50), 1}};
  m.images[1] = im;
  m.points3D[1] = p;
  EXPECT_TRUE(im.ProjectionCenter().isApprox(Eigen::Vector3d(0, 0, -2)));
  EXPECT_NEAR(m.MeanReprojectionError(), 1.0, 1e-12);
}

TEST(ModelIO, TruncatedBinaryNamesFileAndOffset) {
  test::TempDir dir;
  WriteModel(RandomModel(5), dir.path(), ModelFormat::kBinary);
  const std::string full = Bytes(dir / "points3D.bin");
  WriteBytes(dir / "points3D.bin", full.substr(0, full.size() - 5));
  const std::string msg = ErrorOf([&] { ReadModel(dir.path()); });
  EXPECT_NE(msg.find("points3D.bin (byte "), std::string::npos) << msg;
  EXPECT_TRUE(msg.find("file ends in the middle of") != std::string::npos ||
              msg.find("bytes follow") != std::string::npos)
      << msg;
}

TEST(ModelIO, UnknownCameraModelId) {
  Reconstruction m = RandomModel(6);
  std::ostringstream out;
  WriteCamerasBinary(m, out);
  std::string bytes = out.str();
  const std::int32_t bad = 42;
  std::memcpy(&bytes[8 + 4], &bad, 4);  // model id of the first camera
  std::istringstream in(bytes);
  const std::string msg = ErrorOf([&] { ReadCamerasBinary(in, "cameras.bin"); });
  EXPECT_EQ(msg, "cameras.bin (byte 16): unknown camera model id 42");
}

TEST(ModelIO, HugeCountIsRejectedBeforeAllocating) {
  std::string bytes(8, '\0');
  const std::uint64_t n = 1ull << 60;
  std::memcpy(bytes.data(), &n, 8);
  std::istringstream in(bytes);
  const std::string msg = ErrorOf([&] { ReadPoints3DBinary(in, "points3D.bin"); });
  EXPECT_NE(msg.find("header says 1152921504606846976 3D points but only 0 bytes follow"), std::string::npos) << msg;
}

TEST(ModelIO, NaNInBinaryPose) {
  Reconstruction m = RandomModel(7, 1, 0);
  m.images.begin()->second.tvec.x() = std::nan("");
  std::ostringstream out;
  WriteImagesBinary(m, out);
  std::istringstream in(out.str());
  EXPECT_NE(ErrorOf([&] { ReadImagesBinary(in, "images.bin"); }).find("NaN"), std::string::npos);
}

TEST(ModelIO, TextErrorsNameTheLine) {
  std::istringstream wrong_count("# comment\n1 PINHOLE 640 480 500 500 320\n");
  EXPECT_EQ(ErrorOf([&] { ReadCamerasText(wrong_count, "cameras.txt"); }),
            "cameras.txt (line 2): model PINHOLE takes 4 parameters (fx, fy, cx, cy), found 3");
  std::istringstream unknown("1 FISHEYE_42 640 480 1 2 3\n");
  EXPECT_NE(ErrorOf([&] { ReadCamerasText(unknown, "cameras.txt"); }).find("unknown camera model 'FISHEYE_42'"),
            std::string::npos);
  std::istringstream nan_point("1 nan 0 0 1 2 3 0.5\n");
  EXPECT_NE(ErrorOf([&] { ReadPoints3DText(nan_point, "points3D.txt"); }).find("points3D.txt (line 1)"),
            std::string::npos);
  std::istringstream odd_track("1 0 0 0 1 2 3 0.5 4\n");
  EXPECT_NE(ErrorOf([&] { ReadPoints3DText(odd_track, "p.txt"); }).find("pairs"), std::string::npos);
  std::istringstream missing_points("1 1 0 0 0 0 0 0 1 a.jpg\n");
  EXPECT_NE(ErrorOf([&] { ReadImagesText(missing_points, "images.txt"); }).find("file ends before the 2D points"),
            std::string::npos);
}

TEST(ModelIO, InconsistentTrackIsRejected) {
  test::TempDir dir;
  Reconstruction m = RandomModel(8);
  m.points3D.begin()->second.track.push_back({9999, 0});
  WriteModel(m, dir.path(), ModelFormat::kBinary);
  EXPECT_NE(ErrorOf([&] { ReadModel(dir.path()); }).find("missing image 9999"), std::string::npos);
}

TEST(ModelIO, MissingFolderSaysWhatIsExpected) {
  test::TempDir dir;
  EXPECT_NE(ErrorOf([&] { ReadModel(dir / "nothing"); }).find("not a COLMAP model"), std::string::npos);
}

TEST(ModelIO, FailedWriteLeavesEarlierFileIntact) {
  test::TempDir dir;
  const Reconstruction good = RandomModel(9);
  WriteModel(good, dir.path(), ModelFormat::kBinary);
  const std::string before = Bytes(dir / "points3D.bin");
  // A writer that fails half-way (as a full disk would) must not touch the existing file.
  EXPECT_THROW(WriteFileAtomically(dir / "points3D.bin",
                                   [](std::ofstream& out) {
                                     out << "partial";
                                     throw Error(ErrorKind::kInternal, "disk full");
                                   }),
               Error);
  EXPECT_EQ(Bytes(dir / "points3D.bin"), before);
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "temporary file left: " << e.path();
  EXPECT_EQ(ReadModel(dir.path()), good);
}
