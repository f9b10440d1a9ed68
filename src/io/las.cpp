// ASPRS LAS 1.4 (R15) writer: point data record format 2 (x, y, z, intensity, return bits,
// classification, scan angle, user data, point source, 16-bit RGB), no variable length records,
// no coordinate system (a metric model's frame is local). What CloudCompare and BIM tools open.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/version.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

constexpr std::size_t kHeaderSize = 375;  // LAS 1.4
constexpr std::size_t kRecordLength = 26; // point data record format 2

template <typename T>
void Put(std::vector<char>& buf, std::size_t offset, T v) {
  std::memcpy(buf.data() + offset, &v, sizeof(T));  // little endian, as LAS and every host we build on
}

void PutText(std::vector<char>& buf, std::size_t offset, std::size_t size, const std::string& text) {
  std::memcpy(buf.data() + offset, text.data(), std::min(size, text.size()));
}

}  // namespace

void WriteLas(const PointCloud& cloud, const fs::path& path) {
  cloud.Validate(path.string());
  if (cloud.empty()) ThrowBadInput(path.string(), "", "no points to write");
  Eigen::Vector3d lo = cloud.positions[0].cast<double>(), hi = lo;
  for (const auto& p : cloud.positions) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  // 0.1 mm steps from a whole-metre offset; coarser only for a cloud too wide for 32-bit steps.
  double step = 1e-4;
  while ((hi - lo).maxCoeff() / step > 2.0e9) step *= 10;
  const Eigen::Vector3d offset = lo.array().floor();

  std::vector<char> header(kHeaderSize, 0);
  PutText(header, 0, 4, "LASF");
  header[24] = 1;
  header[25] = 4;
  PutText(header, 26, 32, "metricsfm metric model");
  PutText(header, 58, 32, std::string("metricsfm ") + kVersion);
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  Put<std::uint16_t>(header, 90, static_cast<std::uint16_t>(tm.tm_yday + 1));
  Put<std::uint16_t>(header, 92, static_cast<std::uint16_t>(tm.tm_year + 1900));
  Put<std::uint16_t>(header, 94, kHeaderSize);
  Put<std::uint32_t>(header, 96, kHeaderSize);  // the points follow the header: no VLRs
  header[104] = 2;
  Put<std::uint16_t>(header, 105, kRecordLength);
  const std::uint64_t n = cloud.size();
  const auto legacy = static_cast<std::uint32_t>(n <= 0xFFFFFFFFull ? n : 0);  // 0 when only the 64-bit count holds it
  Put<std::uint32_t>(header, 107, legacy);
  Put<std::uint32_t>(header, 111, legacy);  // every point is a first (and only) return
  for (int a = 0; a < 3; ++a) {
    Put<double>(header, 131 + 8 * a, step);
    Put<double>(header, 155 + 8 * a, offset[a]);
    Put<double>(header, 179 + 16 * a, hi[a]);
    Put<double>(header, 187 + 16 * a, lo[a]);
  }
  Put<std::uint64_t>(header, 247, n);
  Put<std::uint64_t>(header, 255, n);

  const ScalarField* intensity = cloud.FindField("intensity");
  WriteFileAtomically(path, [&](std::ofstream& out) {
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    std::vector<char> block;
    constexpr std::size_t kBlock = 1 << 16;
    for (std::size_t start = 0; start < n; start += kBlock) {
      const std::size_t count = std::min<std::size_t>(kBlock, n - start);
      block.assign(count * kRecordLength, 0);
      for (std::size_t i = 0; i < count; ++i) {
        const std::size_t k = start + i, o = i * kRecordLength;
        for (int a = 0; a < 3; ++a)
          Put<std::int32_t>(block, o + 4 * a, static_cast<std::int32_t>(std::llround((cloud.positions[k][a] - offset[a]) / step)));
        if (intensity && !intensity->values.empty())
          Put<std::uint16_t>(block, o + 12, static_cast<std::uint16_t>(std::clamp(intensity->values[k], 0.0, 65535.0)));
        block[o + 14] = 0x09;  // return 1 of 1
        block[o + 15] = 1;     // classification: unclassified
        if (cloud.has_colors())
          for (int c = 0; c < 3; ++c)  // 8-bit colour spread over 16 bits, as the spec asks (255 -> 65535)
            Put<std::uint16_t>(block, o + 20 + 2 * c, static_cast<std::uint16_t>(cloud.colors[k][c] * 257));
      }
      out.write(block.data(), static_cast<std::streamsize>(block.size()));
    }
  });
}

}  // namespace metricsfm
