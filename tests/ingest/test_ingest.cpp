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

TEST(Ingest, LinksKeepTheirOwnNames) {
  // A folder of links to photos elsewhere (a selection, a renamed set): each is the name the folder lists.
  test::TempDir dir;
  fs::create_directories(dir / "originals");
  fs::create_directories(dir / "picked");
  Noise(dir / "originals" / "IMG_0001.png", 32, 32, 1);
  Noise(dir / "originals" / "IMG_0002.png", 32, 32, 2);
  fs::create_symlink(dir / "originals" / "IMG_0002.png", dir / "picked" / "a.png");
  fs::create_symlink(fs::path("..") / "originals" / "IMG_0001.png", dir / "picked" / "b.png");
  const IngestResult r = IngestImages(dir / "picked");
  ASSERT_EQ(r.images.size(), 2u);
  EXPECT_EQ(r.images[0].name, "a.png");
  EXPECT_EQ(r.images[1].name, "b.png");
}

TEST(Ingest, BadFolders) {
  test::TempDir dir;
  EXPECT_NE(IngestError(dir / "missing").find("not a folder of images"), std::string::npos);
  EXPECT_NE(IngestError(dir.path()).find("no images (JPEG, PNG, TIFF or HEIC)"), std::string::npos);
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
    // b.jpg comes from a camera whose clock was never set: it writes zeros.
    exif["Exif.Photo.DateTimeOriginal"] = std::string(n[0] == 'a' ? "2026:03:04 10:20:30" : "0000:00:00 00:00:00");
    exif["Exif.Photo.SubSecTimeOriginal"] = "5";
    image->writeMetadata();
  }
  const IngestResult r = IngestImages(dir.path());
  EXPECT_EQ(r.images[0].capture_time, "2026:03:04 10:20:30.500");
  EXPECT_EQ(r.images[1].capture_time, "") << "an unset clock is no time";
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

namespace {

std::uint32_t Crc32(const std::string& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

void Be32(std::string& s, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) s.push_back(static_cast<char>((v >> shift) & 0xFF));
}

void Chunk(std::string& png, const std::string& type, const std::string& data) {
  Be32(png, static_cast<std::uint32_t>(data.size()));
  png += type + data;
  Be32(png, Crc32(type + data));
}

// A well-formed PNG (IHDR, a small IDAT, IEND; correct CRCs) whose header claims width x height:
// a few hundred bytes that a decoder would have to allocate width x height pixels for.
void PngHeaderOnly(const fs::path& p, std::uint32_t width, std::uint32_t height) {
  std::string ihdr;
  Be32(ihdr, width);
  Be32(ihdr, height);
  ihdr += std::string("\x08\x00\x00\x00\x00", 5);  // 8-bit grey, no interlace
  std::string png = "\x89PNG\r\n\x1a\n";
  Chunk(png, "IHDR", ihdr);
  Chunk(png, "IDAT", std::string(600, '\0'));
  Chunk(png, "IEND", "");
  std::ofstream(p, std::ios::binary) << png;
}

}  // namespace

TEST(Ingest, HugeHeadersAndTruncatedJpegsAreSkippedAndNamed) {
  test::TempDir dir;
  Noise(dir / "a.jpg", 640, 480, 1);
  Noise(dir / "b.jpg", 640, 480, 2);
  Noise(dir / "c.jpg", 640, 480, 3);
  {  // c.jpg cut to a third of its bytes: decodable, but most of it is missing
    const auto size = fs::file_size(dir / "c.jpg");
    fs::resize_file(dir / "c.jpg", size / 3);
  }
  PngHeaderOnly(dir / "huge.png", 100000, 100000);
  const IngestResult r = IngestImages(dir.path());
  ASSERT_EQ(r.images.size(), 2u);
  EXPECT_EQ(r.images[0].name, "a.jpg");
  EXPECT_EQ(r.images[1].name, "b.jpg");
  std::string all;
  for (const auto& w : r.warnings) all += w + "\n";
  EXPECT_NE(all.find("c.jpg: skipped, truncated JPEG (no end-of-image marker)"), std::string::npos) << all;
  EXPECT_NE(all.find("huge.png: skipped, its header claims 100000 x 100000 pixels"), std::string::npos) << all;
  // Past the header check, OpenCV refuses to allocate that much: still a skipped file, no exception.
  IngestOptions loose;
  loose.max_megapixels = 1e9;
  const IngestResult decoded = IngestImages(dir.path(), loose);
  EXPECT_EQ(decoded.images.size(), 2u);
  std::string why;
  for (const auto& w : decoded.warnings) why += w + "\n";
  EXPECT_NE(why.find("huge.png: skipped, corrupt or unreadable image"), std::string::npos) << why;
  // The limit is an option: a lower one skips the good photos too.
  IngestOptions strict;
  strict.max_megapixels = 0.1;
  EXPECT_NE(test::ErrorMessage([&] { IngestImages(dir.path(), strict); }).find("no readable image"), std::string::npos);
}
