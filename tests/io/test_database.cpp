#include <gtest/gtest.h>

#include <sqlite3.h>

#include <fstream>
#include <random>

#include "metricsfm/error.hpp"
#include "metricsfm/io/database.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;

TEST(Database, PairIdConventionOfCOLMAP) {
  EXPECT_EQ(ImagePairToPairId(1, 2), 2147483647ull + 2);
  EXPECT_EQ(ImagePairToPairId(2, 1), ImagePairToPairId(1, 2));
  EXPECT_EQ(ImagePairToPairId(3, 10), 3ull * 2147483647 + 10);
  const auto [a, b] = PairIdToImagePair(ImagePairToPairId(77, 5));
  EXPECT_EQ(a, 5u);
  EXPECT_EQ(b, 77u);
}

TEST(Database, CamerasImagesFeaturesRoundTrip) {
  test::TempDir dir;
  Database db(dir / "database.db");
  DatabaseCamera cam{MakeCamera(CameraModelId::kSimpleRadial, 800, 600, 720.5), true};
  const auto cam_id = db.WriteCamera(cam);
  EXPECT_EQ(cam_id, 1u);
  DatabaseImage im;
  im.name = "sub/a.jpg";
  im.camera_id = cam_id;
  im.prior_tvec = {1, 2, 3};
  const auto id1 = db.WriteImage(im);
  im.name = "b.jpg";
  const auto id2 = db.WriteImage(im);
  EXPECT_EQ(id2, id1 + 1);

  Keypoints k;
  k.cols = 4;
  k.data = {10.5f, 20.5f, 2.0f, 0.3f, 1.5f, 2.5f, 1.0f, -1.0f};
  db.WriteKeypoints(id1, k);
  Descriptors d;
  d.data.resize(2 * 128);
  for (std::size_t i = 0; i < d.data.size(); ++i) d.data[i] = static_cast<std::uint8_t>(i * 7);
  db.WriteDescriptors(id1, d);

  const auto cams = db.ReadCameras();
  ASSERT_EQ(cams.size(), 1u);
  EXPECT_EQ(cams[0].camera.params, cam.camera.params);
  EXPECT_TRUE(cams[0].prior_focal_length);
  const auto images = db.ReadImages();
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[0].name, "sub/a.jpg");
  EXPECT_EQ(images[0].prior_tvec, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(std::isnan(images[0].prior_qvec[0])) << "unknown priors stay NULL";
  EXPECT_EQ(db.FindImage("b.jpg")->image_id, id2);
  EXPECT_FALSE(db.FindImage("c.jpg"));
  EXPECT_EQ(db.ReadKeypoints(id1).data, k.data);
  EXPECT_EQ(db.ReadDescriptors(id1).data, d.data);
  EXPECT_EQ(db.ReadKeypoints(id2).size(), 0u);
}

TEST(Database, MatchesAreStoredInPairOrder) {
  test::TempDir dir;
  Database db(dir / "db.db");
  db.WriteCamera({MakeCamera(CameraModelId::kPinhole, 10, 10, 5), false});
  for (const char* n : {"a", "b", "c"}) {
    DatabaseImage im;
    im.name = n;
    im.camera_id = 1;
    db.WriteImage(im);
  }
  // Written as (3, 1): stored as (1, 3) with columns swapped, read back either way.
  db.WriteMatches(3, 1, {{5, 0}, {6, 1}});
  EXPECT_EQ(db.ReadMatches(1, 3), (FeatureMatches{{0, 5}, {1, 6}}));
  EXPECT_EQ(db.ReadMatches(3, 1), (FeatureMatches{{5, 0}, {6, 1}}));
  const auto pairs = db.MatchPairs();
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].first, ImagePairToPairId(1, 3));
  EXPECT_EQ(pairs[0].second, 2u);

  TwoViewGeometry g;
  g.config = TwoViewConfig::kCalibrated;
  g.inlier_matches = {{5, 0}};
  g.F << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  g.E = g.F * 2;
  g.H = Eigen::Matrix3d::Identity() * 2;
  g.qvec = Eigen::Vector4d(0.9, 0.1, 0.3, 0.2).normalized();
  g.tvec = {0.5, -1, 2};
  db.WriteTwoViewGeometry(3, 1, g);
  const auto back = db.ReadTwoViewGeometry(3, 1);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->config, TwoViewConfig::kCalibrated);
  EXPECT_EQ(back->inlier_matches, g.inlier_matches);
  EXPECT_TRUE(back->F.isApprox(g.F));
  EXPECT_TRUE(back->H.isApprox(g.H));
  EXPECT_TRUE(back->tvec.isApprox(g.tvec));
  const auto stored = db.ReadTwoViewGeometry(1, 3);
  EXPECT_TRUE(stored->F.isApprox(g.F.transpose())) << "the pair is stored from the lower id's side";
  EXPECT_EQ(db.NumRows("two_view_geometries"), 1u);
  db.ClearMatches();
  EXPECT_EQ(db.NumRows("matches"), 0u);
}

TEST(Database, RejectsFileThatIsNotADatabase) {
  test::TempDir dir;
  {
    std::ofstream out(dir / "junk.db");
    out << "this is not sqlite, it is just text long enough to look like a header............";
  }
  try {
    Database db(dir / "junk.db");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(e.what()).find("junk.db"), std::string::npos) << e.what();
  }
}

TEST(Database, OpensADatabaseCreatedByColmap) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  ColmapRunner colmap(dir / "log");
  colmap.Run("database_creator", "database_creator", {"--database_path", (dir / "c.db").string()});
  Database db(dir / "c.db");
  const auto id = db.WriteCamera({MakeCamera(CameraModelId::kOpenCV, 640, 480, 500), false});
  EXPECT_EQ(db.ReadCameras().at(0).camera.camera_id, id);
  EXPECT_EQ(db.NumRows("images"), 0u);
}

TEST(Database, CorruptBlobSizeIsNamed) {
  test::TempDir dir;
  {
    Database db(dir / "db.db");
    db.WriteCamera({MakeCamera(CameraModelId::kPinhole, 10, 10, 5), false});
    DatabaseImage im;
    im.name = "a";
    im.camera_id = 1;
    db.WriteImage(im);
    Keypoints k;
    k.cols = 6;
    k.data.assign(6 * 3, 1.0f);
    db.WriteKeypoints(1, k);
    EXPECT_EQ(db.ReadKeypoints(1).size(), 3u);
    Keypoints bad;
    bad.cols = 5;
    EXPECT_THROW(db.WriteKeypoints(1, bad), Error) << "COLMAP knows 2, 4 or 6 columns only";
  }
  // Another program claims 10 rows for a 3-row blob.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "db.db").c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "UPDATE keypoints SET rows = 10", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
  Database db(dir / "db.db");
  try {
    db.ReadKeypoints(1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("keypoints of image 1: blob holds 72 bytes, expected 240"), std::string::npos)
        << e.what();
  }
}
