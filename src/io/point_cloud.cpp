// PointCloud bookkeeping, plain-text XYZ, and choosing a format by extension.
#include "metricsfm/io/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "text_tokens.hpp"

namespace fs = std::filesystem;

namespace metricsfm {

void PointCloud::reserve(std::size_t n) {
  positions.reserve(n);
  if (has_normals()) normals.reserve(n);
  if (has_colors()) colors.reserve(n);
}

ScalarField* PointCloud::FindField(const std::string& name) {
  for (auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

const ScalarField* PointCloud::FindField(const std::string& name) const {
  return const_cast<PointCloud*>(this)->FindField(name);
}

ScalarField& PointCloud::AddField(const std::string& name, PlyType type) {
  if (auto* f = FindField(name)) return *f;
  fields.push_back({name, type, {}});
  return fields.back();
}

void PointCloud::Validate(const std::string& source) const {
  const std::size_t n = positions.size();
  auto check = [&](std::size_t m, const std::string& what) {
    if (m != 0 && m != n)
      throw Error(ErrorKind::kInternal, source + ": " + what + " has " + std::to_string(m) +
                                            " values for " + std::to_string(n) + " points");
  };
  check(normals.size(), "normals");
  check(colors.size(), "colours");
  for (const auto& f : fields) check(f.values.size(), "field '" + f.name + "'");
}

PointCloud ReadXyz(const fs::path& path) {
  std::ifstream in(path);
  if (!in) ThrowBadInput(path.string(), "", "cannot open for reading");
  io_detail::TextLines lines(in, path.string());
  PointCloud cloud;
  std::string line;
  std::size_t cols = 0;
  bool rgb_first = false;  // 6 columns: xyz rgb when the last three are integers 0-255
  std::vector<double> v;
  while (lines.NextData(line)) {
    auto t = io_detail::SplitWhitespace(line);
    // Also accept comma separation.
    if (t.size() == 1 && line.find(',') != std::string::npos) {
      std::replace(line.begin(), line.end(), ',', ' ');
      t = io_detail::SplitWhitespace(line);
    }
    if (cols == 0) {
      cols = t.size();
      if (cols != 3 && cols != 4 && cols != 6 && cols != 7 && cols != 9)
        lines.Fail("expected 3 (xyz), 6 (xyz rgb or xyz normal) or 9 (xyz rgb normal) columns, found " + std::to_string(cols));
      if (cols == 6) {
        rgb_first = true;
        // Colours are written as integers ("255"), normals as decimals ("1.0").
        for (int k = 3; k < 6; ++k) {
          const auto tok = t[static_cast<std::size_t>(k)];
          unsigned c = 0;
          if (!io_detail::ParseNumber(tok, c) || c > 255) rgb_first = false;
        }
      }
    }
    if (t.size() != cols) lines.Fail("expected " + std::to_string(cols) + " columns like the first line, found " + std::to_string(t.size()));
    v.resize(cols);
    for (std::size_t k = 0; k < cols; ++k) v[k] = io_detail::ParseOrFail<double>(lines, t[k], "number");
    cloud.positions.emplace_back(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
    // 4 and 7 columns carry an intensity after xyz (PTS convention).
    std::size_t k = 3;
    if (cols == 4 || cols == 7) cloud.AddField("intensity").values.push_back(v[k++]);
    if ((cols == 6 && rgb_first) || cols == 7 || cols == 9) {
      cloud.colors.push_back({static_cast<std::uint8_t>(std::clamp(v[k], 0.0, 255.0)),
                              static_cast<std::uint8_t>(std::clamp(v[k + 1], 0.0, 255.0)),
                              static_cast<std::uint8_t>(std::clamp(v[k + 2], 0.0, 255.0))});
      k += 3;
    }
    if ((cols == 6 && !rgb_first) || cols == 9)
      cloud.normals.emplace_back(static_cast<float>(v[k]), static_cast<float>(v[k + 1]), static_cast<float>(v[k + 2]));
  }
  return cloud;
}

void WriteXyz(const PointCloud& cloud, const fs::path& path) {
  cloud.Validate(path.string());
  WriteFileAtomically(path, [&](std::ofstream& out) {
    out.precision(9);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = cloud.positions[i];
      out << p.x() << ' ' << p.y() << ' ' << p.z();
      if (cloud.has_colors())
        out << ' ' << int(cloud.colors[i][0]) << ' ' << int(cloud.colors[i][1]) << ' ' << int(cloud.colors[i][2]);
      if (cloud.has_normals())
        out << ' ' << cloud.normals[i].x() << ' ' << cloud.normals[i].y() << ' ' << cloud.normals[i].z();
      out << '\n';
    }
  }, false);
}

namespace {
std::string LowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}
}  // namespace

PointCloud ReadPointCloud(const fs::path& path) {
  if (!fs::exists(path)) ThrowBadInput(path.string(), "", "no such file");
  const auto ext = LowerExtension(path);
  if (ext == ".ply") return ReadPly(path);
  if (ext == ".pcd") return ReadPcd(path);
  if (ext == ".xyz" || ext == ".txt" || ext == ".pts" || ext == ".csv") return ReadXyz(path);
  ThrowBadInput(path.string(), "", "unknown point cloud extension '" + ext + "' (use .ply, .pcd, .xyz, .txt or .pts)");
}

void WritePointCloud(const PointCloud& cloud, const fs::path& path) {
  const auto ext = LowerExtension(path);
  if (ext == ".ply") return WritePly(cloud, path);
  if (ext == ".pcd") return WritePcd(cloud, path);
  if (ext == ".xyz" || ext == ".txt" || ext == ".pts") return WriteXyz(cloud, path);
  if (ext == ".las") return WriteLas(cloud, path);
  throw Error(ErrorKind::kUsage, path.string() + ": unknown point cloud extension '" + ext + "'");
}

}  // namespace metricsfm
