// Checks before and after decoding a photo: its size from the header alone (a few hundred bytes
// may claim 100000 x 100000 pixels), and whether a JPEG ends: libjpeg decodes a truncated file
// into a grey-filled image with only a warning on stderr.
#include "image_check.hpp"

#include <exiv2/exiv2.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>

namespace fs = std::filesystem;

namespace metricsfm {

bool HeaderPixelSize(const fs::path& path, std::uint64_t& width, std::uint64_t& height) {
  try {
    auto image = Exiv2::ImageFactory::open(path.string());
    image->readMetadata();
    width = image->pixelWidth();
    height = image->pixelHeight();
    return width > 0 && height > 0;
  } catch (const Exiv2::Error&) {
    return false;
  }
}

namespace {

bool IsJpeg(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg";
}

}  // namespace

bool JpegIsComplete(const fs::path& path) {
  if (!IsJpeg(path)) return true;
  std::ifstream in(path, std::ios::binary);
  const std::string d((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(d[i]); };
  if (d.size() < 4 || byte(0) != 0xFF || byte(1) != 0xD8) return false;
  // Walk the marker segments to the first start of scan, then look for the end-of-image marker
  // in the entropy-coded data after it (where a data 0xFF is always followed by 0x00 or a
  // restart marker, so FF D9 cannot occur by chance). Data appended after the image (motion
  // photos) comes after that marker and does not matter.
  std::size_t i = 2;
  while (i + 4 <= d.size()) {
    if (byte(i) != 0xFF) return false;
    const unsigned char marker = byte(i + 1);
    if (marker == 0xFF) {
      ++i;
      continue;
    }
    const std::size_t length = (static_cast<std::size_t>(byte(i + 2)) << 8) | byte(i + 3);
    if (marker == 0xDA) {
      for (std::size_t j = i + 2 + length; j + 1 < d.size(); ++j)
        if (byte(j) == 0xFF && byte(j + 1) == 0xD9) return true;
      return false;
    }
    i += 2 + length;
  }
  return false;
}

}  // namespace metricsfm
