#include <gtest/gtest.h>

#include <exiv2/exiv2.hpp>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/ingest.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

void Noise(const fs::path& p, int w, int h, int seed = 1) {
  cv::Mat img(h, w, CV_8UC3);
  cv::theRNG().state = static_cast<std::uint64_t>(seed);
  cv::randu(img, 0, 255);
  cv::imwrite(p.string(), img);
}

std::string IngestError(const fs::path& dir) {
  return test::ErrorMessage([&] { IngestImages(dir); });
}

}  // namespace

TEST(Ingest, SkipsNonImagesAndCorruptFilesNamingThem) {
  test::TempDir dir;
  Noise(dir / "b.png", 64, 48);
  Noise(dir / "a.jpg", 64, 48);
  std::ofstream(dir / "notes.txt") << "hello";
  std::ofstream(dir / "broken.jpg") << "\xff\xd8\xff garbage";
  const IngestResult r = IngestImages(dir.path());
  ASSERT_EQ(r.images.size(), 2u);
  EXPECT_EQ(r.images[0].name, "a.jpg") << "sorted by name";
  EXPECT_EQ(r.images[1].width, 64);
  ASSERT_EQ(r.warnings.size(), 2u);
  std::string all = r.warnings[0] + r.warnings[1];
  EXPECT_NE(all.find("broken.jpg: skipped, corrupt or unreadable image"), std::string::npos) << all;
  EXPECT_NE(all.find("notes.txt: skipped, not an image"), std::string::npos) << all;
  // No EXIF: COLMAP's default prior, not flagged as known.
  EXPECT_DOUBLE_EQ(r.images[0].focal_px, 1.2 * 64);
  EXPECT_FALSE(r.cameras[0].prior_focal_length);
}

TEST(Ingest, MixedSizesMakeSeveralCameras) {
  test::TempDir dir;
  Noise(dir / "a.png", 64, 48);
  Noise(dir / "b.png", 64, 48);
  Noise(dir / "c.png", 80, 60);
  const IngestResult r = IngestImages(dir.path());
  ASSERT_EQ(r.cameras.size(), 2u);
  EXPECT_EQ(r.images[0].camera, r.images[1].camera);
  EXPECT_NE(r.images[0].camera, r.images[2].camera);
  EXPECT_EQ(r.cameras[1].camera.width, 80u);
}

TEST(Ingest, RecursiveNamesAreRelativePaths) {
  test::TempDir dir;
  fs::create_directories(dir / "day1");
  Noise(dir / "day1" / "x.png", 32, 32);
  Noise(dir / "y.png", 32, 32);
  EXPECT_NE(IngestError(dir.path()).find("only one readable image"), std::string::npos);
  IngestOptions o;
  o.recursive = true;
  const IngestResult r = IngestImages(dir.path(), o);
  ASSERT_EQ(r.images.size(), 2u);
  EXPECT_EQ(r.images[0].name, "day1/x.png");
}

TEST(Ingest, BadFolders) {
  test::TempDir dir;
  EXPECT_NE(IngestError(dir / "missing").find("not a folder of images"), std::string::npos);
  EXPECT_NE(IngestError(dir.path()).find("no images (JPEG, PNG or TIFF)"), std::string::npos);
  std::ofstream(dir / "a.jpg") << "not a jpeg";
  EXPECT_NE(IngestError(dir.path()).find("no readable image"), std::string::npos);
  Noise(dir / "b.png", 64, 48);
  EXPECT_NE(IngestError(dir.path()).find("only one readable image"), std::string::npos);
}

TEST(Ingest, FocalFromExifFields) {
  ExifFocal e;
  e.focal_35mm = 28;
  EXPECT_NEAR(FocalFromExif(e, 4000, 3000), 28.0 / 36.0 * 4000, 1e-9);
  ExifFocal f;
  f.focal_mm = 4.2;
  f.plane_x_res = 1000;  // pixels per cm
  f.plane_unit = 3;
  EXPECT_NEAR(FocalFromExif(f, 4000, 3000), 4.2 * 100, 1e-9);
  f.plane_width = 8000;  // the resolution refers to a sensor image twice as wide
  EXPECT_NEAR(FocalFromExif(f, 4000, 3000), 4.2 * 100 / 2, 1e-9);
  EXPECT_EQ(FocalFromExif(ExifFocal{}, 100, 100), 0);
}

TEST(Ingest, ReadsExifFocalMakeModelAndOrientation) {
  test::TempDir dir;
  Noise(dir / "a.jpg", 400, 300, 1);
  Noise(dir / "b.jpg", 400, 300, 2);
  for (const char* n : {"a.jpg", "b.jpg"}) {
    auto image = Exiv2::ImageFactory::open((dir / n).string());
    image->readMetadata();
    Exiv2::ExifData& exif = image->exifData();
    exif["Exif.Image.Make"] = "Acme";
    exif["Exif.Image.Model"] = "Phone 9";
    exif["Exif.Image.Orientation"] = uint16_t(6);
    exif["Exif.Photo.FocalLengthIn35mmFilm"] = uint16_t(26);
    image->writeMetadata();
  }
  const IngestResult r = IngestImages(dir.path());
  ASSERT_EQ(r.images.size(), 2u);
  EXPECT_EQ(r.images[0].make, "Acme");
  EXPECT_EQ(r.images[0].model, "Phone 9");
  EXPECT_EQ(r.images[0].orientation, 6);
  EXPECT_TRUE(r.images[0].focal_from_exif);
  EXPECT_NEAR(r.images[0].focal_px, 26.0 / 36.0 * 400, 1e-9);
  ASSERT_EQ(r.cameras.size(), 1u);
  EXPECT_TRUE(r.cameras[0].prior_focal_length);
  EXPECT_EQ(r.images[0].width, 400) << "stored layout: orientation recorded, not applied";
}
