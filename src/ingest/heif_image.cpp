#include "heif_image.hpp"

#include <libheif/heif.h>

#include <algorithm>
#include <cctype>
#include <memory>
#include <opencv2/imgproc.hpp>

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

struct ContextDeleter {
  void operator()(heif_context* c) const { heif_context_free(c); }
};
struct HandleDeleter {
  void operator()(heif_image_handle* h) const { heif_image_handle_release(h); }
};
struct ImageDeleter {
  void operator()(heif_image* i) const { heif_image_release(i); }
};
using Context = std::unique_ptr<heif_context, ContextDeleter>;
using Handle = std::unique_ptr<heif_image_handle, HandleDeleter>;
using Image = std::unique_ptr<heif_image, ImageDeleter>;

// The primary image's handle, or null with `error` set.
Handle OpenPrimary(const fs::path& path, Context& ctx, std::string& error) {
  ctx.reset(heif_context_alloc());
  heif_error e = heif_context_read_from_file(ctx.get(), path.c_str(), nullptr);
  if (e.code != heif_error_Ok) {
    error = e.message ? e.message : "not a HEIF file";
    return nullptr;
  }
  heif_image_handle* h = nullptr;
  e = heif_context_get_primary_image_handle(ctx.get(), &h);
  if (e.code != heif_error_Ok) {
    error = e.message ? e.message : "no primary image";
    return nullptr;
  }
  return Handle(h);
}

// HEIF's EXIF item starts with a 4-byte big-endian offset to the TIFF header.
std::string ExifBlock(heif_image_handle* h) {
  heif_item_id id = 0;
  if (heif_image_handle_get_list_of_metadata_block_IDs(h, "Exif", &id, 1) < 1) return "";
  const std::size_t size = heif_image_handle_get_metadata_size(h, id);
  if (size < 4) return "";
  std::string data(size, '\0');
  if (heif_image_handle_get_metadata(h, id, data.data()).code != heif_error_Ok) return "";
  const auto byte = [&](std::size_t i) { return static_cast<std::uint32_t>(static_cast<unsigned char>(data[i])); };
  const std::size_t offset = (byte(0) << 24) | (byte(1) << 16) | (byte(2) << 8) | byte(3);
  if (offset > size - 4) return "";
  return data.substr(4 + offset);
}

}  // namespace

bool IsHeifFile(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".heic" || ext == ".heif" || ext == ".hif";
}

bool ReadHeifHeader(const fs::path& path, HeifHeader& header, std::string& error) {
  Context ctx;
  const Handle h = OpenPrimary(path, ctx, error);
  if (!h) return false;
  header.width = heif_image_handle_get_width(h.get());
  header.height = heif_image_handle_get_height(h.get());
  header.bit_depth = heif_image_handle_get_luma_bits_per_pixel(h.get());
  header.exif = ExifBlock(h.get());
  return header.width > 0 && header.height > 0;
}

cv::Mat DecodeHeif(const fs::path& path, std::string& error) {
  Context ctx;
  const Handle h = OpenPrimary(path, ctx, error);
  if (!h) return {};
  heif_image* raw = nullptr;
  // Interleaved 8-bit RGB: libheif reduces 10- and 12-bit images to it.
  const heif_error e = heif_decode_image(h.get(), &raw, heif_colorspace_RGB, heif_chroma_interleaved_RGB, nullptr);
  if (e.code != heif_error_Ok) {
    error = e.message ? e.message : "cannot decode";
    return {};
  }
  const Image image(raw);
  int stride = 0;
  const std::uint8_t* data = heif_image_get_plane_readonly(image.get(), heif_channel_interleaved, &stride);
  const int w = heif_image_get_width(image.get(), heif_channel_interleaved);
  const int rows = heif_image_get_height(image.get(), heif_channel_interleaved);
  if (!data || w <= 0 || rows <= 0) {
    error = "decoded to no pixels";
    return {};
  }
  const cv::Mat rgb(rows, w, CV_8UC3, const_cast<std::uint8_t*>(data), static_cast<std::size_t>(stride));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);  // copies out of libheif's buffer
  return bgr;
}

}  // namespace metricsfm
