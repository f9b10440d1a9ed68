// Reference scan readers the io stage lacks: Leica PTS and PTX text, and ASPRS LAS 1.2-1.4
// (point formats 0-3). PLY, PCD and XYZ go through io.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "metricsfm/error.hpp"
#include "metricsfm/eval.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

std::vector<double> ParseNumbers(const std::string& line) {
  std::vector<double> v;
  const char* p = line.data();
  const char* end = p + line.size();
  while (p < end) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r')) ++p;
    if (p >= end) break;
    double x = 0;
    auto [next, ec] = std::from_chars(p, end, x);
    if (ec != std::errc()) return {};  // not a numeric line
    v.push_back(x);
    p = next;
  }
  return v;
}

struct LineReader {
  LineReader(const fs::path& path) : in(path), name(path.string()) {}
  std::ifstream in;
  std::string name;
  std::size_t line_no = 0;
  std::string line;
  bool Next() {
    while (std::getline(in, line)) {
      ++line_no;
      if (line.find_first_not_of(" \t\r") != std::string::npos) return true;
    }
    return false;
  }
  [[noreturn]] void Fail(const std::string& problem) const {
    ThrowBadInput(name, "line " + std::to_string(line_no), problem);
  }
};

// Adds x y z [intensity] [r g b] columns (PTS and PTX rows).
void AddRow(PointCloud& cloud, const std::vector<double>& v, const Eigen::Matrix4d* T, LineReader& r,
            std::size_t expected_cols) {
  if (v.size() != expected_cols) r.Fail("expected " + std::to_string(expected_cols) + " columns, found " + std::to_string(v.size()));
  Eigen::Vector4d p(v[0], v[1], v[2], 1.0);
  if (T) p = *T * p;
  cloud.positions.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  if (v.size() >= 6) {
    const std::size_t c = v.size() == 7 ? 4 : 3;
    cloud.colors.push_back({static_cast<std::uint8_t>(std::clamp(v[c], 0.0, 255.0)),
                            static_cast<std::uint8_t>(std::clamp(v[c + 1], 0.0, 255.0)),
                            static_cast<std::uint8_t>(std::clamp(v[c + 2], 0.0, 255.0))});
  }
  if (v.size() == 4 || v.size() == 7) cloud.AddField("intensity").values.push_back(v[3]);
}

std::string LowerExtension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

template <typename T>
T Get(const std::vector<char>& buf, std::size_t offset) {
  T v;
  std::memcpy(&v, buf.data() + offset, sizeof(T));  // LAS is little endian, as is every host we build on
  return v;
}

}  // namespace

PointCloud ReadPts(const fs::path& path) {
  LineReader r(path);
  if (!r.in) ThrowBadInput(path.string(), "", "cannot open for reading");
  PointCloud cloud;
  std::size_t cols = 0;
  while (r.Next()) {
    const auto v = ParseNumbers(r.line);
    if (v.empty()) r.Fail("not a line of numbers");
    if (v.size() == 1) continue;  // the point count that opens each block
    if (cols == 0) {
      cols = v.size();
      if (cols != 3 && cols != 4 && cols != 6 && cols != 7)
        r.Fail("expected x y z [intensity] [r g b], found " + std::to_string(cols) + " columns");
    }
    AddRow(cloud, v, nullptr, r, cols);
  }
  if (cloud.empty()) ThrowBadInput(path.string(), "", "no points (empty PTS file)");
  return cloud;
}

PointCloud ReadPtx(const fs::path& path) {
  LineReader r(path);
  if (!r.in) ThrowBadInput(path.string(), "", "cannot open for reading");
  PointCloud cloud;
  std::size_t cols_per_row = 0;
  while (r.Next()) {
    // Header: columns, rows, scanner position, 3 axis lines, a 4x4 matrix (row vectors: the last
    // row is the translation), then columns x rows points.
    const auto c = ParseNumbers(r.line);
    if (c.size() != 1) r.Fail("expected the PTX header's column count");
    if (!r.Next()) r.Fail("header ends after the column count");
    const auto rows = ParseNumbers(r.line);
    if (rows.size() != 1) r.Fail("expected the PTX header's row count");
    if (c[0] < 0 || rows[0] < 0 || c[0] * rows[0] > 1e10) r.Fail("implausible scan size");
    const auto n = static_cast<std::size_t>(c[0] * rows[0]);
    for (int i = 0; i < 4; ++i) {
      if (!r.Next() || ParseNumbers(r.line).size() != 3) r.Fail("expected 3 numbers (scanner position/axes)");
    }
    Eigen::Matrix4d M;
    for (int i = 0; i < 4; ++i) {
      if (!r.Next()) r.Fail("header ends inside the 4x4 transformation");
      const auto row = ParseNumbers(r.line);
      if (row.size() != 4) r.Fail("expected 4 numbers (transformation matrix row)");
      for (int j = 0; j < 4; ++j) M(i, j) = row[static_cast<std::size_t>(j)];
    }
    const Eigen::Matrix4d T = M.transpose();  // p' = T p with column vectors
    for (std::size_t k = 0; k < n; ++k) {
      if (!r.Next()) r.Fail("scan ends after " + std::to_string(k) + " of " + std::to_string(n) + " points");
      const auto v = ParseNumbers(r.line);
      if (cols_per_row == 0) {
        cols_per_row = v.size();
        if (cols_per_row != 3 && cols_per_row != 4 && cols_per_row != 6 && cols_per_row != 7)
          r.Fail("expected x y z [intensity] [r g b], found " + std::to_string(cols_per_row) + " columns");
      }
      if (v.size() >= 3 && v[0] == 0 && v[1] == 0 && v[2] == 0) continue;  // no return
      AddRow(cloud, v, &T, r, cols_per_row);
    }
  }
  if (cloud.empty()) ThrowBadInput(path.string(), "", "no points (empty PTX file)");
  return cloud;
}

PointCloud ReadLas(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowBadInput(path.string(), "", "cannot open for reading");
  std::vector<char> header(375, 0);
  in.read(header.data(), 375);
  const auto got = static_cast<std::size_t>(in.gcount());
  if (got < 227 || std::memcmp(header.data(), "LASF", 4) != 0)
    ThrowBadInput(path.string(), "byte 0", "not a LAS file (no LASF signature or header shorter than 227 bytes)");
  const int major = static_cast<unsigned char>(header[24]), minor = static_cast<unsigned char>(header[25]);
  if (major != 1 || minor < 0 || minor > 4)
    ThrowBadInput(path.string(), "byte 24", "LAS version " + std::to_string(major) + "." + std::to_string(minor) + " (1.0-1.4 are read)");
  const auto header_size = Get<std::uint16_t>(header, 94);
  const auto data_offset = Get<std::uint32_t>(header, 96);
  const int format_byte = static_cast<unsigned char>(header[104]);
  if (format_byte & 0xC0) ThrowBadInput(path.string(), "byte 104", "compressed LAZ data (decompress it to LAS first)");
  const int format = format_byte & 0x3F;
  if (format > 3) ThrowBadInput(path.string(), "byte 104", "point data format " + std::to_string(format) + " (formats 0-3 are read)");
  const auto record_length = Get<std::uint16_t>(header, 105);
  static constexpr std::array<int, 4> kMinLength{20, 28, 26, 34};
  if (record_length < kMinLength[static_cast<std::size_t>(format)])
    ThrowBadInput(path.string(), "byte 105", "point record length " + std::to_string(record_length) + " too short for format " + std::to_string(format));
  std::uint64_t count = Get<std::uint32_t>(header, 107);
  if (minor >= 4 && got >= 255 && header_size >= 375) {
    const auto count64 = Get<std::uint64_t>(header, 247);
    if (count64 != 0) count = count64;
  }
  const Eigen::Vector3d scale(Get<double>(header, 131), Get<double>(header, 139), Get<double>(header, 147));
  const Eigen::Vector3d offset(Get<double>(header, 155), Get<double>(header, 163), Get<double>(header, 171));
  if (count == 0) ThrowBadInput(path.string(), "byte 107", "no points (the header counts 0)");
  in.clear();  // a file shorter than 375 bytes set eof above
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  if (data_offset < header_size || data_offset > file_size || (file_size - data_offset) / record_length < count)
    ThrowBadInput(path.string(), "byte 96", "header promises " + std::to_string(count) + " points of " +
                                                std::to_string(record_length) + " bytes from byte " +
                                                std::to_string(data_offset) + ", the file has " + std::to_string(file_size) + " bytes");
  in.seekg(data_offset);
  PointCloud cloud;
  cloud.positions.reserve(count);
  const bool rgb = format == 2 || format == 3;
  if (rgb) cloud.colors.reserve(count);
  auto& intensity = cloud.AddField("intensity", PlyType::kUInt16);
  intensity.values.reserve(count);
  const std::size_t rgb_at = format == 2 ? 20 : 28;
  std::vector<char> block;
  const std::uint64_t per_block = std::max<std::uint64_t>(1, (4u << 20) / record_length);
  bool wide_colour = false;
  std::vector<std::array<std::uint16_t, 3>> raw_rgb;
  for (std::uint64_t done = 0; done < count;) {
    const std::uint64_t n = std::min(per_block, count - done);
    block.resize(n * record_length);
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    if (static_cast<std::uint64_t>(in.gcount()) != block.size())
      ThrowBadInput(path.string(), "point " + std::to_string(done), "file ends inside the point records");
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::size_t o = i * record_length;
      const Eigen::Vector3d p(Get<std::int32_t>(block, o) * scale.x() + offset.x(),
                              Get<std::int32_t>(block, o + 4) * scale.y() + offset.y(),
                              Get<std::int32_t>(block, o + 8) * scale.z() + offset.z());
      cloud.positions.push_back(p.cast<float>());
      intensity.values.push_back(Get<std::uint16_t>(block, o + 12));
      if (rgb) {
        std::array<std::uint16_t, 3> c{Get<std::uint16_t>(block, o + rgb_at), Get<std::uint16_t>(block, o + rgb_at + 2),
                                       Get<std::uint16_t>(block, o + rgb_at + 4)};
        if (c[0] > 255 || c[1] > 255 || c[2] > 255) wide_colour = true;
        raw_rgb.push_back(c);
      }
    }
    done += n;
  }
  // The spec asks for 16-bit colour; many writers store 8-bit values. Scale only when wide.
  for (const auto& c : raw_rgb)
    cloud.colors.push_back({static_cast<std::uint8_t>(wide_colour ? c[0] >> 8 : c[0]),
                            static_cast<std::uint8_t>(wide_colour ? c[1] >> 8 : c[1]),
                            static_cast<std::uint8_t>(wide_colour ? c[2] >> 8 : c[2])});
  return cloud;
}

PointCloud ReadReferenceCloud(const fs::path& path) {
  if (!fs::exists(path)) ThrowBadInput(path.string(), "", "no such file");
  if (fs::is_directory(path)) ThrowBadInput(path.string(), "", "is a folder, not a point cloud file");
  if (fs::file_size(path) == 0) ThrowBadInput(path.string(), "", "empty file");
  const std::string ext = LowerExtension(path);
  PointCloud cloud;
  if (ext == ".pts") {
    cloud = ReadPts(path);
  } else if (ext == ".ptx") {
    cloud = ReadPtx(path);
  } else if (ext == ".las") {
    cloud = ReadLas(path);
  } else if (ext == ".laz") {
    ThrowBadInput(path.string(), "", "compressed LAZ is not read (decompress it to LAS first)");
  } else {
    cloud = ReadPointCloud(path);
  }
  if (cloud.empty()) ThrowBadInput(path.string(), "", "no points");
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.positions[i].allFinite()) ThrowBadInput(path.string(), "point " + std::to_string(i), "non-finite coordinate");
  return cloud;
}

}  // namespace metricsfm
