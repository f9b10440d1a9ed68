// PLY writer: ASCII or binary of either byte order, the cloud's positions, normals, colours and
// scalar fields, binary records built in blocks of a few MB; files written to a temporary name
// and renamed.
#include <algorithm>
#include <cstring>
#include <fstream>

#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "byte_order.hpp"

namespace metricsfm {
namespace {

template <typename T>
void PutValue(char*& p, T v, bool swap) {
  if (swap) v = io_detail::SwapBytes(v);
  std::memcpy(p, &v, sizeof(T));
  p += sizeof(T);
}

void PutAs(char*& p, PlyType t, double v, bool swap) {
  switch (t) {
    case PlyType::kInt8: PutValue(p, static_cast<std::int8_t>(v), swap); break;
    case PlyType::kUInt8: PutValue(p, static_cast<std::uint8_t>(v), swap); break;
    case PlyType::kInt16: PutValue(p, static_cast<std::int16_t>(v), swap); break;
    case PlyType::kUInt16: PutValue(p, static_cast<std::uint16_t>(v), swap); break;
    case PlyType::kInt32: PutValue(p, static_cast<std::int32_t>(v), swap); break;
    case PlyType::kUInt32: PutValue(p, static_cast<std::uint32_t>(v), swap); break;
    case PlyType::kFloat32: PutValue(p, static_cast<float>(v), swap); break;
    case PlyType::kFloat64: PutValue(p, v, swap); break;
  }
}

}  // namespace

void WritePly(const PointCloud& cloud, std::ostream& out, PlyFormat format) {
  cloud.Validate("PLY writer");
  const bool normals = cloud.has_normals(), colors = cloud.has_colors();
  std::vector<const ScalarField*> fields;
  for (const auto& f : cloud.fields)
    if (!f.values.empty()) fields.push_back(&f);
  out << "ply\nformat "
      << (format == PlyFormat::kAscii ? "ascii" : format == PlyFormat::kBinaryLittleEndian ? "binary_little_endian" : "binary_big_endian")
      << " 1.0\ncomment written by metricsfm\nelement vertex " << cloud.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n";
  if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const auto* f : fields) out << "property " << PlyTypeName(f->type) << ' ' << f->name << "\n";
  out << "end_header\n";

  const std::size_t n = cloud.size();
  if (format == PlyFormat::kAscii) {
    out.precision(9);
    for (std::size_t i = 0; i < n; ++i) {
      const auto& p = cloud.positions[i];
      out << p.x() << ' ' << p.y() << ' ' << p.z();
      if (normals) out << ' ' << cloud.normals[i].x() << ' ' << cloud.normals[i].y() << ' ' << cloud.normals[i].z();
      if (colors) out << ' ' << int(cloud.colors[i][0]) << ' ' << int(cloud.colors[i][1]) << ' ' << int(cloud.colors[i][2]);
      for (const auto* f : fields) {
        const bool is_float = f->type == PlyType::kFloat32 || f->type == PlyType::kFloat64;
        if (is_float) out << ' ' << f->values[i];
        else out << ' ' << static_cast<long long>(f->values[i]);
      }
      out << '\n';
    }
    return;
  }
  const bool swap = format == PlyFormat::kBinaryBigEndian;
  std::size_t record = 12 + (normals ? 12 : 0) + (colors ? 3 : 0);
  for (const auto* f : fields) record += static_cast<std::size_t>(PlyTypeSize(f->type));
  const std::size_t block = std::max<std::size_t>(1, (4u << 20) / record);
  std::vector<char> buf(block * record);
  for (std::size_t first = 0; first < n; first += block) {
    const std::size_t m = std::min(block, n - first);
    char* p = buf.data();
    for (std::size_t i = first; i < first + m; ++i) {
      if (!swap) {
        std::memcpy(p, cloud.positions[i].data(), 12);
        p += 12;
        if (normals) { std::memcpy(p, cloud.normals[i].data(), 12); p += 12; }
      } else {
        for (int k = 0; k < 3; ++k) PutValue(p, cloud.positions[i][k], true);
        if (normals) for (int k = 0; k < 3; ++k) PutValue(p, cloud.normals[i][k], true);
      }
      if (colors) { std::memcpy(p, cloud.colors[i].data(), 3); p += 3; }
      for (const auto* f : fields) PutAs(p, f->type, f->values[i], swap);
    }
    out.write(buf.data(), static_cast<std::streamsize>(m * record));
  }
}

void WritePly(const PointCloud& cloud, const std::filesystem::path& path, PlyFormat format) {
  WriteFileAtomically(path, [&](std::ofstream& out) { WritePly(cloud, out, format); }, true);
}

}  // namespace metricsfm
