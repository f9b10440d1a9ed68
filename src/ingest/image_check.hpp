// Internal to ingest: what the header says of a photo's size, and whether a JPEG is complete.
#pragma once

#include <cstdint>
#include <filesystem>

namespace metricsfm {

// Width and height from the header, without decoding; false when they cannot be read.
bool HeaderPixelSize(const std::filesystem::path& path, std::uint64_t& width, std::uint64_t& height);
// False for a JPEG without an end-of-image marker after its scan data (truncated); true for
// complete JPEGs and for other formats.
bool JpegIsComplete(const std::filesystem::path& path);

}  // namespace metricsfm
