// The names COLMAP and the dense stage see. COLMAP's text models split lines on spaces and its
// dense configuration files are read line by line, so a name with a leading space or a newline
// passes every stage and then breaks stereo fusion; the user's name is kept for the reports.
#include <opencv2/imgcodecs.hpp>

#include <cctype>
#include <set>

#include "heif_image.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/ingest.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

bool SafeChar(unsigned char c) { return std::isalnum(c) || c == '.' || c == '_' || c == '-'; }

// `name` with "_<k>" before its extension.
std::string Numbered(const std::string& name, int k) {
  const std::size_t slash = name.rfind('/');
  const std::size_t dot = name.rfind('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
  const std::string stem = has_ext ? name.substr(0, dot) : name, ext = has_ext ? name.substr(dot) : "";
  return stem + "_" + std::to_string(k) + ext;
}

}  // namespace

std::string SafeImageName(const std::string& name, bool decoded_copy) {
  std::string out;
  bool component_start = true;
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '/') {
      if (!component_start) out += '/';
      component_start = true;
      continue;
    }
    if (component_start && c == '.') out += '_';  // no hidden files, no ".."
    out += SafeChar(c) ? ch : '_';
    component_start = false;
  }
  if (out.empty() || out.back() == '/') out += "image";
  if (decoded_copy) out += ".jpg";
  return out;
}

void AssignSafeNames(std::vector<InputImage>& images) {
  std::set<std::string> used;
  for (auto& im : images) {
    const std::string base = SafeImageName(im.name, IsHeifFile(im.path));
    std::string file = base;
    for (int k = 2; used.count(file); ++k) file = Numbered(base, k);
    used.insert(file);
    im.file = file;
  }
}

void StageImage(const InputImage& image, const fs::path& folder) {
  const fs::path dest = folder / image.file;
  fs::create_directories(dest.parent_path());
  std::error_code ec;
  fs::remove(dest, ec);
  if (IsHeifFile(image.path)) {
    // COLMAP cannot read HEIF: it gets a JPEG of the decoded pixels (quality 95, far above what
    // SIFT notices), written under a temporary name so a killed run leaves no half image.
    std::string error;
    const cv::Mat bgr = DecodeHeif(image.path, error);
    if (bgr.empty()) ThrowBadInput(image.path.string(), "", "cannot decode the HEIF image: " + error);
    const fs::path tmp = dest.string() + ".tmp.jpg";
    if (!cv::imwrite(tmp.string(), bgr, {cv::IMWRITE_JPEG_QUALITY, 95}))
      ThrowBadInput(tmp.string(), "", "cannot write the decoded image");
    fs::rename(tmp, dest);
    return;
  }
  fs::create_symlink(fs::absolute(image.path), dest, ec);
  if (ec) fs::copy_file(image.path, dest, fs::copy_options::overwrite_existing);  // a file system without links
}

}  // namespace metricsfm
