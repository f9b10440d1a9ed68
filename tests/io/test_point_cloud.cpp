#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <fstream>
#include <random>
#include <sstream>

#include "metricsfm/error.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;

namespace {

PointCloud RandomCloud(std::size_t n, bool normals, bool colors, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-10, 10);
  PointCloud c;
  ScalarField dist{"distance", PlyType::kFloat64, {}};
  ScalarField label{"segment_id", PlyType::kInt32, {}};
  ScalarField cls{"class", PlyType::kUInt8, {}};
  for (std::size_t i = 0; i < n; ++i) {
    c.positions.emplace_back(u(rng), u(rng), u(rng));
    if (normals) c.normals.push_back(Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized());
    if (colors) c.colors.push_back({static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i * 3), 7});
    dist.values.push_back(static_cast<double>(u(rng)) * 0.001);
    label.values.push_back(static_cast<double>(i) - 5);
    cls.values.push_back(static_cast<double>(i % 4));
  }
  c.fields = {dist, label, cls};
  return c;
}

void ExpectSameCloud(const PointCloud& a, const PointCloud& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.has_normals(), b.has_normals());
  ASSERT_EQ(a.has_colors(), b.has_colors());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_LE((a.positions[i] - b.positions[i]).norm(), tol) << i;
    if (a.has_normals()) {
      ASSERT_LE((a.normals[i] - b.normals[i]).norm(), tol) << i;
    }
    if (a.has_colors()) {
      ASSERT_EQ(a.colors[i], b.colors[i]) << i;
    }
  }
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (std::size_t k = 0; k < a.fields.size(); ++k) {
    EXPECT_EQ(a.fields[k].name, b.fields[k].name);
    EXPECT_EQ(a.fields[k].type, b.fields[k].type);
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a.fields[k].values[i], b.fields[k].values[i], tol * 1e-3);
  }
}

std::string PlyError(const std::string& bytes) {
  std::istringstream in(bytes);
  return test::ErrorMessage([&] { ReadPly(in, "cloud.ply"); });
}

}  // namespace

class PlyRoundTrip : public ::testing::TestWithParam<PlyFormat> {};

TEST_P(PlyRoundTrip, PositionsNormalsColoursAndTypedFields) {
  const PointCloud c = RandomCloud(1000, true, true);
  std::stringstream buf;
  WritePly(c, buf, GetParam());
  const PointCloud back = ReadPly(buf, "mem.ply");
  ExpectSameCloud(c, back, GetParam() == PlyFormat::kAscii ? 1e-5 : 0.0);
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PlyRoundTrip,
                         ::testing::Values(PlyFormat::kAscii, PlyFormat::kBinaryLittleEndian, PlyFormat::kBinaryBigEndian));

TEST(Ply, BigEndianBytesAreReallySwapped) {
  PointCloud c;
  c.positions = {{1.0f, 2.0f, 3.0f}};
  std::stringstream buf;
  WritePly(c, buf, PlyFormat::kBinaryBigEndian);
  const std::string s = buf.str();
  const std::string body = s.substr(s.find("end_header\n") + 11);
  ASSERT_EQ(body.size(), 12u);
  // 1.0f is 0x3f800000: big endian puts 0x3f first.
  EXPECT_EQ(static_cast<unsigned char>(body[0]), 0x3f);
  EXPECT_EQ(static_cast<unsigned char>(body[3]), 0x00);
}

TEST(Ply, ReadsMeshLabStyleFileWithFacesAndDoubleCoordinates) {
  // double xyz, uchar colours called diffuse_*, an alpha channel, then a face element.
  std::string ply =
      "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\n"
      "property double x\nproperty double y\nproperty double z\n"
      "property uchar diffuse_red\nproperty uchar diffuse_green\nproperty uchar diffuse_blue\nproperty uchar alpha\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 255 0 0 255\n1 0 0 0 255 0 128\n0 1 0.5 0 0 255 0\n3 0 1 2\n";
  std::istringstream in(ply);
  const PointCloud c = ReadPly(in, "mesh.ply");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_FLOAT_EQ(c.positions[2].z(), 0.5f);
  EXPECT_EQ(c.colors[1], (std::array<std::uint8_t, 3>{0, 255, 0}));
  ASSERT_NE(c.FindField("alpha"), nullptr);
  EXPECT_EQ(c.FindField("alpha")->values[1], 128);
  EXPECT_EQ(c.FindField("alpha")->type, PlyType::kUInt8);
}

TEST(Ply, SkipsBinaryElementsBeforeTheVertices) {
  // A camera element with a list property precedes the vertices.
  std::ostringstream out;
  out << "ply\nformat binary_little_endian 1.0\nelement meta 2\nproperty list uchar float values\n"
         "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  auto put = [&](auto v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); };
  put(std::uint8_t{2}); put(1.0f); put(2.0f);
  put(std::uint8_t{0});
  put(4.0f); put(5.0f); put(6.0f);
  std::istringstream in(out.str());
  const PointCloud c = ReadPly(in, "x.ply");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.positions[0], Eigen::Vector3f(4, 5, 6));
}

TEST(Ply, HeaderThatLiesAboutItsCountNamesOffset) {
  PointCloud c = RandomCloud(10, false, false);
  c.fields.clear();
  std::stringstream buf;
  WritePly(c, buf, PlyFormat::kBinaryLittleEndian);
  std::string s = buf.str();
  const auto pos = s.find("element vertex 10");
  s.replace(pos, 17, "element vertex 11");
  const std::string msg = PlyError(s);
  EXPECT_NE(msg.find("cloud.ply (byte "), std::string::npos) << msg;
  EXPECT_NE(msg.find("header promises 11 vertices"), std::string::npos) << msg;
}

TEST(Ply, AsciiHeaderThatLiesNamesLine) {
  const std::string msg = PlyError("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                   "property float z\nend_header\n1 2 3\n4 5 6\n");
  EXPECT_EQ(msg, "cloud.ply (line 9): header promises 3 vertex elements but the file ends after 2");
}

TEST(Ply, HugeVertexCountRejectedBeforeAllocating) {
  const std::string msg = PlyError("ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\n"
                                   "property float x\nproperty float y\nproperty float z\nend_header\n");
  EXPECT_NE(msg.find("only 0 bytes follow"), std::string::npos) << msg;
}

TEST(Ply, BadHeaders) {
  EXPECT_NE(PlyError("PLY\n").find("not a PLY file"), std::string::npos);
  EXPECT_NE(PlyError("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n").find("exactly one each of x, y, z"),
            std::string::npos);
  EXPECT_NE(PlyError("ply\nformat binary 1.0\n").find("unknown PLY format"), std::string::npos);
  EXPECT_NE(PlyError("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\n").find("unknown property type"),
            std::string::npos);
  EXPECT_NE(PlyError("ply\nformat ascii 1.0\nelement vertex 1\n").find("no end_header"), std::string::npos);
  EXPECT_NE(PlyError("ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int i\nend_header\n").find("no vertex element"),
            std::string::npos);
}

TEST(Ply, NaNCoordinateIsNamed) {
  const std::string msg = PlyError("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                                   "property float z\nend_header\n1 2 3\n4 nan 6\n");
  EXPECT_EQ(msg, "cloud.ply (vertex 1): coordinate is NaN or infinite");
}

TEST(Ply, AtomicFileWriteAndRead) {
  test::TempDir dir;
  const PointCloud c = RandomCloud(100, false, true);
  WritePly(c, dir / "c.ply");
  ExpectSameCloud(c, ReadPly(dir / "c.ply"), 0);
  EXPECT_THROW(ReadPly(dir / "missing.ply"), Error);
}

TEST(Xyz, ColumnsAreDetected) {
  test::TempDir dir;
  {
    std::ofstream out(dir / "a.xyz");
    out << "# x y z r g b\n1 2 3 255 0 10\n4 5 6 0 128 255\n";
    std::ofstream out2(dir / "b.txt");
    out2 << "1,2,3\n4,5,6\n";
    std::ofstream out3(dir / "c.xyz");
    out3 << "0 0 0 0.0 0.0 1.0\n";
  }
  const PointCloud a = ReadXyz(dir / "a.xyz");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_TRUE(a.has_colors());
  EXPECT_EQ(a.colors[1][1], 128);
  EXPECT_EQ(ReadPointCloud(dir / "b.txt").positions[1], Eigen::Vector3f(4, 5, 6));
  const PointCloud c = ReadXyz(dir / "c.xyz");
  EXPECT_TRUE(c.has_normals());
  EXPECT_FALSE(c.has_colors());
  WriteXyz(a, dir / "out.xyz");
  ExpectSameCloud(a, ReadXyz(dir / "out.xyz"), 1e-6);
}

TEST(Xyz, RaggedFileNamesLine) {
  test::TempDir dir;
  {
    std::ofstream out(dir / "r.xyz");
    out << "1 2 3\n4 5\n";
  }
  try {
    ReadXyz(dir / "r.xyz");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("r.xyz (line 2): expected 3 columns"), std::string::npos) << e.what();
  }
}

TEST(Pcd, RoundTripThroughPCL) {
  test::TempDir dir;
  PointCloud c = RandomCloud(500, true, true);
  for (auto& f : c.fields) f.type = PlyType::kFloat64;  // PCD fields are written as doubles
  WritePcd(c, dir / "c.pcd");
  ExpectSameCloud(c, ReadPointCloud(dir / "c.pcd"), 0);
}

TEST(Pcd, CorruptFileIsBadInput) {
  test::TempDir dir;
  {
    std::ofstream out(dir / "bad.pcd");
    out << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100\nHEIGHT 1\n"
           "POINTS 100\nDATA binary\n\x01\x02";
  }
  EXPECT_THROW(ReadPcd(dir / "bad.pcd"), Error);
}

TEST(Pcd, EmptyAndLyingFilesAreBadInputNotACrash) {
  // PCL 1.13 itself crashes on an empty file; our header check must catch it first.
  test::TempDir dir;
  std::ofstream(dir / "empty.pcd").close();
  EXPECT_THROW(ReadPcd(dir / "empty.pcd"), Error);
  {
    std::ofstream out(dir / "lies.pcd");
    out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 3\nDATA ascii\n0 0 0\n";
  }
  try {
    ReadPcd(dir / "lies.pcd");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not match POINTS 3"), std::string::npos) << e.what();
  }
}

TEST(Pcd, ReadsTheRealRoomScanAsPCLDoes) {
  METRICSFM_REQUIRE_SHARED_DATA(dir, "pcl_room_scan");
  const PointCloud c = ReadPcd(dir / "room_scan1.pcd");
  // Our reader agrees with PCL's on every finite point of a real binary_compressed file.
  pcl::PointCloud<pcl::PointXYZ> ref;
  ASSERT_EQ(pcl::io::loadPCDFile(dir / "room_scan1.pcd", ref), 0);
  std::size_t k = 0;
  for (const auto& p : ref.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    ASSERT_LT(k, c.size());
    ASSERT_EQ(c.positions[k], Eigen::Vector3f(p.x, p.y, p.z)) << k;
    ++k;
  }
  EXPECT_EQ(k, c.size());
  EXPECT_GT(c.size(), 100000u);
  EXPECT_LT(c.size(), 120000u);
  Eigen::Vector3f lo = c.positions[0], hi = lo;
  for (const auto& p : c.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // A room: metres, a few metres across, a ceiling a couple of metres up.
  const Eigen::Vector3f extent = hi - lo;
  EXPECT_GT(extent.x(), 2.0f);
  EXPECT_LT(extent.maxCoeff(), 30.0f);
  EXPECT_GT(extent.z(), 1.5f);
}

TEST(PointCloud, UnknownExtension) {
  test::TempDir dir;
  {
    std::ofstream out(dir / "x.las2");
    out << "x";
  }
  EXPECT_THROW(ReadPointCloud(dir / "x.las2"), Error);
}
