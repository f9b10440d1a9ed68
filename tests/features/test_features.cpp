#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/features.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

// Dark background with bright discs at known pixel centres (OpenCV convention: integers).
cv::Mat Blobs(int scale) {
  cv::Mat img(240 * scale, 320 * scale, CV_8UC1, cv::Scalar(20));
  for (int y = 40; y < 240; y += 60)
    for (int x = 40; x < 320; x += 60) cv::circle(img, {x * scale, y * scale}, 6 * scale, cv::Scalar(230), cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0 * scale);
  return img;
}

}  // namespace

TEST(Features, KeypointsUseCOLMAPsPixelConvention) {
  // A disc centred on pixel (x, y) of the array is at (x + 0.5, y + 0.5) in COLMAP's convention,
  // at every blob size (SIFT octave).
  for (int scale : {1, 2}) {
    test::TempDir dir;
    cv::imwrite((dir / "blobs.png").string(), Blobs(scale));
    Keypoints k;
    Descriptors d;
    ExtractSift(dir / "blobs.png", {}, k, d);
    ASSERT_GE(k.size(), 15u);
    ASSERT_EQ(d.size(), k.size());
    const double step = 60.0 * scale, first = 40.0 * scale;
    int centred = 0;
    for (std::size_t i = 0; i < k.size(); ++i) {
      const double dx = std::fmod(k.data[i * 4] - 0.5 - first + 100 * step, step);
      const double dy = std::fmod(k.data[i * 4 + 1] - 0.5 - first + 100 * step, step);
      if (std::min(dx, step - dx) < 0.05 * scale && std::min(dy, step - dy) < 0.05 * scale) ++centred;
    }
    EXPECT_GE(centred, 15) << "blob keypoints must sit at +0.5 px (scale " << scale << ")";
  }
}

TEST(Features, RootSiftDescriptorsAreUnitLengthTimes512) {
  test::TempDir dir;
  cv::Mat img(240, 320, CV_8UC1);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
  cv::imwrite((dir / "noise.png").string(), img);
  for (bool root : {true, false}) {
    FeatureOptions o;
    o.root_sift = root;
    o.max_features = 300;
    Keypoints k;
    Descriptors d;
    ExtractSift(dir / "noise.png", o, k, d);
    ASSERT_GT(d.size(), 50u);
    EXPECT_LE(d.size(), 310u) << "feature cap";
    for (std::size_t i = 0; i < d.size(); ++i) {
      double sq = 0;
      for (int j = 0; j < 128; ++j) sq += std::pow(d.data[i * 128 + static_cast<std::size_t>(j)] / 512.0, 2);
      ASSERT_NEAR(std::sqrt(sq), 1.0, 0.05) << "descriptor " << i << (root ? " (RootSIFT)" : "");
    }
  }
}

// RootSIFT is the square root of the L1-normalised descriptor, so its squares, normalised to sum 1,
// are the plain descriptor normalised to sum 1: the same histogram. A flag that changes nothing,
// or that L2-normalises both ways, fails this.
TEST(Features, RootSiftSquaredIsThePlainDescriptorL1Normalised) {
  test::TempDir dir;
  cv::Mat img(240, 320, CV_8UC1);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
  cv::imwrite((dir / "noise.png").string(), img);
  Keypoints k[2];
  Descriptors d[2];
  for (int root = 0; root < 2; ++root) {
    FeatureOptions o;
    o.root_sift = root == 1;
    o.max_features = 300;
    ExtractSift(dir / "noise.png", o, k[root], d[root]);
  }
  ASSERT_GT(d[0].size(), 50u);
  ASSERT_EQ(k[0].data, k[1].data) << "the flag must change the descriptors only";
  ASSERT_EQ(d[0].size(), d[1].size());
  std::size_t differ = 0;
  double worst = 0;
  for (std::size_t i = 0; i < d[0].size(); ++i) {
    double plain_sum = 0, root_sq_sum = 0;
    for (std::size_t j = 0; j < 128; ++j) {
      const double r = d[1].data[i * 128 + j];
      plain_sum += d[0].data[i * 128 + j];
      root_sq_sum += r * r;
    }
    bool same = true;
    for (std::size_t j = 0; j < 128; ++j) {
      const double r = d[1].data[i * 128 + j];
      worst = std::max(worst, std::abs(r * r / root_sq_sum - d[0].data[i * 128 + j] / plain_sum));
      same = same && d[0].data[i * 128 + j] == d[1].data[i * 128 + j];
    }
    differ += same ? 0 : 1;
  }
  // Byte rounding moves a share by at most ~0.001 (a RootSIFT byte of 250 is off by 0.5).
  EXPECT_LT(worst, 0.003);
  EXPECT_EQ(differ, d[0].size()) << "RootSIFT and plain SIFT descriptors must differ";
}

TEST(Features, LargeImagesAreReducedAndKeypointsScaledBack) {
  test::TempDir dir;
  cv::imwrite((dir / "big.png").string(), Blobs(2));  // 640 x 480
  FeatureOptions o;
  o.max_image_size = 320;
  Keypoints k;
  Descriptors d;
  ExtractSift(dir / "big.png", o, k, d);
  ASSERT_GE(k.size(), 15u);
  float max_x = 0;
  for (std::size_t i = 0; i < k.size(); ++i) max_x = std::max(max_x, k.data[i * 4]);
  EXPECT_GT(max_x, 400) << "coordinates are in the full-resolution image";
}

TEST(Features, ParallelExtractionWritesEveryImage) {
  test::TempDir dir;
  Database db(dir / "db.db");
  const auto cam = db.WriteCamera({MakeCamera(CameraModelId::kSimpleRadial, 320, 240, 300), false});
  std::vector<FeatureJob> jobs;
  for (int i = 0; i < 5; ++i) {
    cv::Mat img(240, 320, CV_8UC1);
    cv::randu(img, 0, 255);
    cv::GaussianBlur(img, img, cv::Size(0, 0), 1.2);
    const fs::path p = dir / ("i" + std::to_string(i) + ".png");
    cv::imwrite(p.string(), img);
    DatabaseImage im;
    im.name = p.filename().string();
    im.camera_id = cam;
    jobs.push_back({db.WriteImage(im), p});
  }
  FeatureOptions o;
  o.threads = 2;
  const FeatureStats s = ExtractFeatures(jobs, db, o);
  EXPECT_EQ(s.images, 5u);
  EXPECT_EQ(db.NumRows("keypoints"), 5u);
  EXPECT_EQ(db.NumRows("descriptors"), 5u);
  std::size_t sum = 0;
  for (const auto& j : jobs) sum += db.ReadKeypoints(j.image_id).size();
  EXPECT_EQ(sum, s.keypoints);
}

TEST(Features, UnreadableImageLeavesTheDatabaseAsItWas) {
  test::TempDir dir;
  Database db(dir / "db.db");
  const auto cam = db.WriteCamera({MakeCamera(CameraModelId::kSimpleRadial, 320, 240, 300), false});
  cv::Mat img(240, 320, CV_8UC1);
  cv::randu(img, 0, 255);
  cv::imwrite((dir / "good.png").string(), img);
  std::ofstream(dir / "bad.png") << "nope";
  DatabaseImage a, b;
  a.name = "good.png";
  a.camera_id = cam;
  b.name = "bad.png";
  b.camera_id = cam;
  const std::vector<FeatureJob> jobs = {{db.WriteImage(a), dir / "good.png"}, {db.WriteImage(b), dir / "bad.png"}};
  try {
    ExtractFeatures(jobs, db, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.png"), std::string::npos);
  }
  EXPECT_EQ(db.NumRows("keypoints"), 0u) << "rolled back";
}
