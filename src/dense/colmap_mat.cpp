// COLMAP's Mat<float> file: "width&height&channels&" in text, then the values as float32
// little-endian, channel-major (planar). COLMAP reads the three numbers with operator>> and
// seeks to just after the third '&', so nothing may follow it before the data.
#include <bit>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "metricsfm/dense.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

static_assert(std::endian::native == std::endian::little, "COLMAP maps are little-endian; add a byte swap");

// Reads "<digits>&" starting at `pos`; returns the number and advances pos.
long long ReadField(const std::string& s, std::size_t& pos, const fs::path& path, const char* what) {
  std::size_t start = pos;
  while (pos < s.size() && pos - start < 12 && s[pos] >= '0' && s[pos] <= '9') ++pos;
  if (pos == start || pos >= s.size() || s[pos] != '&')
    ThrowBadInput(path.string(), "byte " + std::to_string(start),
                  std::string("not a COLMAP depth/normal map: expected ") + what + " followed by '&'");
  const long long v = std::stoll(s.substr(start, pos - start));
  ++pos;
  return v;
}

}  // namespace

DenseMap ReadColmapMat(const fs::path& path) {
  const std::string bytes = ReadFileToString(path);
  std::size_t pos = 0;
  const long long w = ReadField(bytes, pos, path, "the width");
  const long long h = ReadField(bytes, pos, path, "the height");
  const long long c = ReadField(bytes, pos, path, "the channel count");
  if (w <= 0 || h <= 0 || c <= 0 || w > 100000 || h > 100000 || c > 16)
    ThrowBadInput(path.string(), "header", "implausible size " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                                               std::to_string(c));
  const std::size_t n = static_cast<std::size_t>(w * h * c);
  const std::size_t have = bytes.size() - pos;
  if (have != n * sizeof(float))
    ThrowBadInput(path.string(), "byte " + std::to_string(pos),
                  "header promises " + std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c) +
                      " floats (" + std::to_string(n * sizeof(float)) + " bytes) but " + std::to_string(have) +
                      " bytes follow");
  DenseMap m(static_cast<int>(w), static_cast<int>(h), static_cast<int>(c));
  std::memcpy(m.data.data(), bytes.data() + pos, n * sizeof(float));
  return m;
}

void WriteColmapMat(const DenseMap& m, const fs::path& path) {
  if (m.width <= 0 || m.height <= 0 || m.channels <= 0 ||
      m.data.size() != static_cast<std::size_t>(m.width) * m.height * m.channels)
    throw Error(ErrorKind::kInternal, "WriteColmapMat: map size disagrees with its data (" + path.string() + ")");
  WriteFileAtomically(path, [&](std::ofstream& out) {
    out << m.width << '&' << m.height << '&' << m.channels << '&';
    out.write(reinterpret_cast<const char*>(m.data.data()),
              static_cast<std::streamsize>(m.data.size() * sizeof(float)));
  });
}

}  // namespace metricsfm
