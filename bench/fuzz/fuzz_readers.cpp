// libFuzzer entry points, one binary per reader (selected by METRICSFM_FUZZ_TARGET at compile
// time). A reader may reject its input only with metricsfm::Error; anything else (a crash, an
// ASan report, another exception type) is a finding.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "metricsfm/error.hpp"
#include "metricsfm/io.hpp"

namespace {

// Readers that take a path get the bytes through a private temporary file.
std::filesystem::path TempFile(const char* ext) {
  static const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("metricsfm-fuzz-" + std::to_string(::getpid()) + ext);
  return p;
}

void WriteTemp(const std::filesystem::path& p, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

void Target(const std::uint8_t* data, std::size_t size) {
  using namespace metricsfm;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  std::istringstream in(bytes);
#if defined(FUZZ_CAMERAS_BIN)
  ReadCamerasBinary(in, "cameras.bin");
#elif defined(FUZZ_IMAGES_BIN)
  ReadImagesBinary(in, "images.bin");
#elif defined(FUZZ_POINTS3D_BIN)
  ReadPoints3DBinary(in, "points3D.bin");
#elif defined(FUZZ_MODEL_TEXT)
  // One input drives all three text readers: the first byte picks which.
  if (bytes.empty()) return;
  std::istringstream rest(bytes.substr(1));
  switch (bytes[0] % 3) {
    case 0: ReadCamerasText(rest, "cameras.txt"); break;
    case 1: ReadImagesText(rest, "images.txt"); break;
    default: ReadPoints3DText(rest, "points3D.txt"); break;
  }
#elif defined(FUZZ_PLY)
  const PointCloud c = ReadPly(in, "cloud.ply");
  std::ostringstream out;
  WritePly(c, out, PlyFormat::kBinaryLittleEndian);  // whatever was read must write back
#elif defined(FUZZ_XYZ)
  WriteTemp(TempFile(".xyz"), data, size);
  ReadXyz(TempFile(".xyz"));
#elif defined(FUZZ_PCD)
  WriteTemp(TempFile(".pcd"), data, size);
  ReadPcd(TempFile(".pcd"));
#elif defined(FUZZ_DATABASE)
  WriteTemp(TempFile(".db"), data, size);
  Database db(TempFile(".db"));
  db.ReadCameras();
  for (const auto& im : db.ReadImages()) {
    db.ReadKeypoints(im.image_id);
    db.ReadDescriptors(im.image_id);
  }
  for (const auto& [pair, rows] : db.TwoViewGeometryPairs()) {
    const auto [a, b] = PairIdToImagePair(pair);
    db.ReadTwoViewGeometry(a, b);
    db.ReadMatches(b, a);
  }
#else
#error "define one FUZZ_* target"
#endif
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    Target(data, size);
  } catch (const metricsfm::Error&) {
    // A clear rejection is the expected outcome for bad bytes.
  }
  return 0;
}
