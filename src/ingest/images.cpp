// Photos to InputImages. Pixels are kept as stored (EXIF orientation is recorded, not applied),
// because COLMAP reads the stored layout too and every stage must agree on pixel coordinates.
#include <exiv2/exiv2.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/ingest.hpp"
#include "heif_image.hpp"
#include "image_check.hpp"

namespace fs = std::filesystem;

namespace metricsfm {

double FocalFromExif(const ExifFocal& e, int width, int height) {
  const double long_side = std::max(width, height);
  if (e.focal_35mm > 0) return e.focal_35mm / 36.0 * long_side;  // 35 mm film is 36 mm wide
  if (e.focal_mm > 0 && e.plane_x_res > 0) {
    const double mm_per_unit = e.plane_unit == 3 ? 10.0 : e.plane_unit == 4 ? 1.0 : 25.4;
    const double pixels_per_mm = e.plane_x_res / mm_per_unit;
    // The resolution refers to the full sensor image; scale when this image is smaller.
    const double ref = e.plane_width > 0 ? static_cast<double>(e.plane_width) : static_cast<double>(width);
    return e.focal_mm * pixels_per_mm * (static_cast<double>(width) / ref);
  }
  return 0;
}

namespace {

bool IsImageExtension(std::string ext) {
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".heic" ||
         ext == ".heif" || ext == ".hif";
}

double Rational(const Exiv2::ExifData& exif, const char* key) {
  const auto it = exif.findKey(Exiv2::ExifKey(key));
  if (it == exif.end() || it->count() == 0) return 0;
  const double v = it->toFloat(0);
  return std::isfinite(v) && v > 0 ? v : 0;
}

std::string Text(const Exiv2::ExifData& exif, const char* key) {
  const auto it = exif.findKey(Exiv2::ExifKey(key));
  if (it == exif.end()) return "";
  std::string s = it->toString();
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

// "YYYY:MM:DD HH:MM:SS" and its sub-seconds as one sortable text; "" for a malformed stamp
// (cameras write blanks or zeros when their clock was never set).
std::string CaptureTime(const std::string& stamp, const std::string& subsec) {
  static const char* kShape = "dddd:dd:dd dd:dd:dd";
  if (stamp.size() < 19) return "";
  for (int i = 0; i < 19; ++i)
    if (kShape[i] == 'd' ? !std::isdigit(static_cast<unsigned char>(stamp[static_cast<std::size_t>(i)]))
                         : stamp[static_cast<std::size_t>(i)] != kShape[i])
      return "";
  if (stamp.compare(0, 4, "0000") == 0) return "";
  std::string digits;
  for (char c : subsec)
    if (std::isdigit(static_cast<unsigned char>(c)) && digits.size() < 3) digits += c;
  digits.resize(3, '0');
  return stamp.substr(0, 19) + "." + digits;
}

void ApplyExif(const Exiv2::ExifData& exif, InputImage& im) {
  if (exif.empty()) return;
  im.make = Text(exif, "Exif.Image.Make");
  im.model = Text(exif, "Exif.Image.Model");
  im.capture_time = CaptureTime(Text(exif, "Exif.Photo.DateTimeOriginal"), Text(exif, "Exif.Photo.SubSecTimeOriginal"));
  const double orientation = Rational(exif, "Exif.Image.Orientation");
  if (orientation >= 1 && orientation <= 8) im.orientation = static_cast<int>(orientation);
  ExifFocal f;
  f.focal_mm = Rational(exif, "Exif.Photo.FocalLength");
  f.focal_35mm = Rational(exif, "Exif.Photo.FocalLengthIn35mmFilm");
  f.plane_x_res = Rational(exif, "Exif.Photo.FocalPlaneXResolution");
  const double unit = Rational(exif, "Exif.Photo.FocalPlaneResolutionUnit");
  if (unit > 0) f.plane_unit = static_cast<int>(unit);
  f.plane_width = static_cast<int>(Rational(exif, "Exif.Photo.PixelXDimension"));
  im.focal_px = FocalFromExif(f, im.width, im.height);
  im.focal_from_exif = im.focal_px > 0;
}

// EXIF fields of one file; an image without EXIF (PNG, stripped JPEG) gives defaults.
void ReadExif(const fs::path& path, InputImage& im) {
  try {
    if (IsHeifFile(path)) {
      HeifHeader header;
      std::string error;
      if (!ReadHeifHeader(path, header, error) || header.exif.empty()) return;
      Exiv2::ExifData exif;
      Exiv2::ExifParser::decode(exif, reinterpret_cast<const Exiv2::byte*>(header.exif.data()),
                                static_cast<std::uint32_t>(header.exif.size()));
      ApplyExif(exif, im);
      im.orientation = 1;  // the decoded pixels already have the file's rotation boxes applied
      return;
    }
    auto image = Exiv2::ImageFactory::open(path.string());
    image->readMetadata();
    ApplyExif(image->exifData(), im);
  } catch (const Exiv2::Error&) {
    // Unreadable metadata is not fatal: the pixels decide whether the image is usable.
  }
}

// Refusals decided before decoding: a header claiming more pixels than the limit.
std::string ImageProblem(const fs::path& f, const IngestOptions& options) {
  std::uint64_t w = 0, h = 0;
  HeifHeader heif;
  std::string error;
  if (IsHeifFile(f)) {
    if (!ReadHeifHeader(f, heif, error)) return "unreadable HEIF (" + error + ")";
    w = static_cast<std::uint64_t>(heif.width);
    h = static_cast<std::uint64_t>(heif.height);
  } else if (!HeaderPixelSize(f, w, h)) {
    return "";
  }
  const double megapixels = static_cast<double>(w) * static_cast<double>(h) / 1e6;
  if (megapixels <= options.max_megapixels) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, "its header claims %llu x %llu pixels (%.0f megapixels, over the limit of %.0f)",
                static_cast<unsigned long long>(w), static_cast<unsigned long long>(h), megapixels, options.max_megapixels);
  return buf;
}

cv::Mat DecodeForCheck(const fs::path& f) {
  std::string error;
  if (IsHeifFile(f)) return DecodeHeif(f, error);
  try {
    return cv::imread(f.string(), cv::IMREAD_GRAYSCALE | cv::IMREAD_IGNORE_ORIENTATION);
  } catch (const cv::Exception&) {
    return {};  // OpenCV refuses sizes it cannot hold: the file is skipped as unreadable
  }
}

}  // namespace

IngestResult IngestImages(const fs::path& dir, const IngestOptions& options) {
  if (!fs::is_directory(dir)) ThrowBadInput(dir.string(), "", "not a folder of images");
  Exiv2::LogMsg::setLevel(Exiv2::LogMsg::mute);
  IngestResult result;
  std::vector<fs::path> files;
  auto consider = [&](const fs::directory_entry& e) {
    if (!e.is_regular_file()) return;
    if (IsImageExtension(e.path().extension().string())) files.push_back(e.path());
    else if (e.path().filename().string()[0] != '.')
      result.warnings.push_back(e.path().string() + ": skipped, not an image (JPEG, PNG, TIFF or HEIC)");
  };
  if (options.recursive)
    for (const auto& e : fs::recursive_directory_iterator(dir)) consider(e);
  else
    for (const auto& e : fs::directory_iterator(dir)) consider(e);
  std::sort(files.begin(), files.end());

  std::map<std::tuple<std::string, std::string, int, int>, std::uint32_t> groups;
  for (const auto& f : files) {
    InputImage im;
    im.path = fs::absolute(f);
    // The name as the folder lists it: fs::relative would follow a link to its target's path.
    im.name = f.lexically_relative(dir).generic_string();
    const std::string problem = ImageProblem(f, options);
    if (!problem.empty()) {
      result.warnings.push_back(f.string() + ": skipped, " + problem);
      continue;
    }
    // Decoding the pixels is the only reliable test of a corrupt file.
    const cv::Mat pixels = DecodeForCheck(f);
    if (pixels.empty() || pixels.cols < 16 || pixels.rows < 16) {
      result.warnings.push_back(f.string() + ": skipped, corrupt or unreadable image");
      continue;
    }
    if (!JpegIsComplete(f)) {
      result.warnings.push_back(f.string() + ": skipped, truncated JPEG (no end-of-image marker)");
      continue;
    }
    im.width = pixels.cols;
    im.height = pixels.rows;
    ReadExif(f, im);
    if (!im.focal_from_exif) im.focal_px = 1.2 * std::max(im.width, im.height);  // COLMAP's default prior
    const auto key = std::make_tuple(im.make, im.model, im.width, im.height);
    auto it = groups.find(key);
    if (it == groups.end()) {
      CameraGroup g;
      g.id = static_cast<std::uint32_t>(result.cameras.size() + 1);
      g.make = im.make;
      g.model = im.model;
      g.camera = MakeCamera(CameraModelId::kSimpleRadial, static_cast<std::uint64_t>(im.width),
                            static_cast<std::uint64_t>(im.height), im.focal_px);
      g.camera.camera_id = g.id;
      g.prior_focal_length = im.focal_from_exif;
      result.cameras.push_back(g);
      it = groups.emplace(key, g.id).first;
    }
    im.camera = it->second;
    result.images.push_back(std::move(im));
  }
  AssignSafeNames(result.images);
  if (result.images.empty())
    ThrowBadInput(dir.string(), "", files.empty() ? "no images (JPEG, PNG, TIFF or HEIC) in the folder" : "no readable image in the folder");
  if (result.images.size() < 2)
    ThrowBadInput(dir.string(), "", "only one readable image: a reconstruction needs at least two views");
  return result;
}

}  // namespace metricsfm

namespace metricsfm {

void IngestOptions::Check() const { CheckPositive("IngestOptions.max_megapixels", max_megapixels); }

OptionList IngestOptions::ToList() const {
  return OptionList().Add("recursive", recursive).Add("max_megapixels", max_megapixels);
}

}  // namespace metricsfm
