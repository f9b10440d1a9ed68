// HEIC/HEIF photos as phones write them, made by libheif's own encoder (heif-enc) from generated
// images: 8-bit from a JPEG with EXIF, 10-bit from a 16-bit PNG. And the safe names COLMAP sees.
#include <gtest/gtest.h>

#include <exiv2/exiv2.hpp>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "metricsfm/ingest.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

// A smooth picture with edges (random blobs), so that lossy HEVC keeps it recognisable.
cv::Mat Picture(int w, int h, int seed) {
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(90, 120, 150));
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  for (int i = 0; i < 60; ++i)
    cv::circle(img, {rng.uniform(0, w), rng.uniform(0, h)}, rng.uniform(4, w / 6),
               cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)), cv::FILLED);
  return img;
}

void AddExif(const fs::path& jpeg) {
  auto image = Exiv2::ImageFactory::open(jpeg.string());
  image->readMetadata();
  Exiv2::ExifData& exif = image->exifData();
  exif["Exif.Image.Make"] = "Apple";
  exif["Exif.Image.Model"] = "iPhone 13";
  exif["Exif.Image.Orientation"] = uint16_t(6);
  exif["Exif.Photo.FocalLengthIn35mmFilm"] = uint16_t(26);
  image->writeMetadata();
}

double Psnr(const cv::Mat& a, const cv::Mat& b) {
  const double p = cv::PSNR(a, b);
  std::printf("PSNR %.1f dB\n", p);
  return p;
}

}  // namespace

TEST(Heif, EightAndTenBitPhotosAreReadWithTheirExif) {
  METRICSFM_REQUIRE_TOOL("heif-enc", "libheif-examples");
  test::TempDir dir;
  const fs::path src = dir / "src", photos = dir / "photos";
  fs::create_directories(src);
  fs::create_directories(photos);
  const cv::Mat a = Picture(480, 320, 1), b = Picture(480, 320, 2);
  cv::imwrite((src / "a.jpg").string(), a, {cv::IMWRITE_JPEG_QUALITY, 98});
  AddExif(src / "a.jpg");
  cv::Mat b16;
  b.convertTo(b16, CV_16UC3, 257);
  cv::imwrite((src / "b.png").string(), b16);
  ASSERT_EQ(test::RunTool({"heif-enc", "-q", "90", "-o", (photos / "IMG_0001.HEIC").string(), (src / "a.jpg").string()}), 0);
  ASSERT_EQ(test::RunTool({"heif-enc", "-q", "90", "-b", "10", "-o", (photos / "IMG_0002.heic").string(),
                           (src / "b.png").string()}), 0);

  const IngestResult r = IngestImages(photos);
  ASSERT_EQ(r.images.size(), 2u);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  const InputImage& eight = r.images[0];
  EXPECT_EQ(eight.name, "IMG_0001.HEIC");
  EXPECT_EQ(eight.file, "IMG_0001.HEIC.jpg") << "COLMAP cannot read HEIF: it gets a decoded copy";
  EXPECT_EQ(eight.width, 480);
  EXPECT_EQ(eight.height, 320);
  EXPECT_EQ(eight.make, "Apple");
  EXPECT_EQ(eight.model, "iPhone 13");
  EXPECT_TRUE(eight.focal_from_exif);
  EXPECT_NEAR(eight.focal_px, 26.0 / 36.0 * 480, 1e-9);
  EXPECT_EQ(eight.orientation, 1) << "HEIF's own rotation boxes are applied on decoding; EXIF's tag does not apply again";
  const InputImage& ten = r.images[1];
  EXPECT_FALSE(ten.focal_from_exif);
  EXPECT_NEAR(ten.focal_px, 1.2 * 480, 1e-9);
  EXPECT_NE(eight.camera, ten.camera) << "different make and model: different cameras";

  // The staged copies are the pictures (HEVC at quality 90, then JPEG at 95).
  const fs::path staged = dir / "staged";
  for (const auto& im : r.images) StageImage(im, staged);
  const cv::Mat a_out = cv::imread((staged / eight.file).string()), b_out = cv::imread((staged / ten.file).string());
  ASSERT_FALSE(a_out.empty());
  ASSERT_FALSE(b_out.empty());
  EXPECT_GT(Psnr(a_out, a), 25.0) << "HEVC 4:2:0 blurs the saturated edges";
  EXPECT_GT(Psnr(b_out, b), 25.0) << "10-bit reduced to 8 bits, not to its low byte";
  EXPECT_LT(Psnr(a_out, b), 15.0) << "the comparison can tell two pictures apart";
}

TEST(Heif, CorruptAndHugeHeifFilesAreSkippedByName) {
  METRICSFM_REQUIRE_TOOL("heif-enc", "libheif-examples");
  test::TempDir dir;
  const fs::path photos = dir / "photos";
  fs::create_directories(photos);
  for (int i = 0; i < 2; ++i) cv::imwrite((photos / ("ok" + std::to_string(i) + ".png")).string(), Picture(200, 150, i));
  ASSERT_EQ(test::RunTool({"heif-enc", "-q", "80", "-o", (dir / "full.heic").string(), (photos / "ok0.png").string()}), 0);
  // A third of the bytes: the container or the coded image is cut.
  std::ifstream in(dir / "full.heic", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(photos / "cut.heic", std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  std::ofstream(photos / "text.heic") << "not a HEIF file";
  IngestOptions o;
  o.max_megapixels = 0.02;  // below the 0.03 MP of the good images
  EXPECT_NE(test::ErrorMessage([&] { IngestImages(photos, o); }).find("no readable image"), std::string::npos);
  const IngestResult r = IngestImages(photos);
  ASSERT_EQ(r.images.size(), 2u);
  ASSERT_EQ(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].find("cut.heic: skipped"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[1].find("text.heic: skipped, unreadable HEIF"), std::string::npos) << r.warnings[1];
}

TEST(SafeNames, WhatColmapSeesHasNoSpacesNewlinesOrHiddenFiles) {
  EXPECT_EQ(SafeImageName("img_0001.jpg"), "img_0001.jpg") << "a safe name is kept as it is";
  EXPECT_EQ(SafeImageName("sub/IMG-2.JPG"), "sub/IMG-2.JPG");
  EXPECT_EQ(SafeImageName(" lead.jpg"), "_lead.jpg");
  EXPECT_EQ(SafeImageName("two\nlines.jpg"), "two_lines.jpg");
  EXPECT_EQ(SafeImageName("K\xc3\xbc" "che 1.jpg"), "K__che_1.jpg");
  EXPECT_EQ(SafeImageName(".hidden.jpg"), "_.hidden.jpg");
  EXPECT_EQ(SafeImageName("a/../b.jpg"), "a/_../b.jpg");
  EXPECT_EQ(SafeImageName("IMG_1.HEIC", true), "IMG_1.HEIC.jpg");

  std::vector<InputImage> images(4);
  images[0].name = "a b.jpg";
  images[1].name = "a_b.jpg";
  images[2].name = "a\tb.jpg";
  images[3].name = "c.jpg";
  AssignSafeNames(images);
  EXPECT_EQ(images[0].file, "a_b.jpg");
  EXPECT_EQ(images[1].file, "a_b_2.jpg") << "two names that meet are numbered";
  EXPECT_EQ(images[2].file, "a_b_3.jpg");
  EXPECT_EQ(images[3].file, "c.jpg");
}

TEST(SafeNames, StagingLinksTheUsersFileAndNeverTouchesIt) {
  test::TempDir dir;
  fs::create_directories(dir / "photos");
  cv::imwrite((dir / "photos" / " a\nb.png").string(), Picture(64, 48, 3));
  const auto before = fs::last_write_time(dir / "photos" / " a\nb.png");
  InputImage im;
  im.name = " a\nb.png";
  im.path = dir / "photos" / im.name;
  im.file = SafeImageName(im.name);
  StageImage(im, dir / "ws" / "images");
  EXPECT_TRUE(fs::is_symlink(dir / "ws" / "images" / "_a_b.png"));
  EXPECT_EQ(cv::imread((dir / "ws" / "images" / "_a_b.png").string()).cols, 64);
  StageImage(im, dir / "ws" / "images");  // again: replaces its own link
  EXPECT_EQ(fs::last_write_time(im.path), before);
}
