// Internal to ingest: HEIC/HEIF photos (an iPhone's default) through libheif. Pixels come out as
// the HEIF file means them to be shown: its rotation and mirror boxes applied (the standard makes
// them, not the EXIF orientation tag, what says how to display the image), 10-bit reduced to 8.
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace metricsfm {

bool IsHeifFile(const std::filesystem::path& path);

struct HeifHeader {
  int width = 0, height = 0;  // after the rotation boxes
  int bit_depth = 8;
  std::string exif;           // the EXIF block as TIFF bytes ("II*\0..."), empty when absent
};

// The primary image's size and EXIF from the container, without decoding; false with `error`
// set when libheif cannot read the file.
bool ReadHeifHeader(const std::filesystem::path& path, HeifHeader& header, std::string& error);
// The primary image as 8-bit BGR; empty with `error` set when it cannot be decoded.
cv::Mat DecodeHeif(const std::filesystem::path& path, std::string& error);

}  // namespace metricsfm
