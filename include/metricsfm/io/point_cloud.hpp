// Point clouds as structure of arrays, and their file formats: PLY (ascii, binary little and
// big endian, any property types), PCD (through PCL) and plain-text XYZ.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace metricsfm {

// PLY scalar types, named as the PLY spec names them (with their int8.. aliases).
enum class PlyType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };
int PlyTypeSize(PlyType type);
const char* PlyTypeName(PlyType type);

struct ScalarField {
  std::string name;
  PlyType type = PlyType::kFloat32;  // type written back to PLY
  std::vector<double> values;
};

struct PointCloud {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;                  // empty or one per point
  std::vector<std::array<std::uint8_t, 3>> colors;       // empty or one per point
  std::vector<ScalarField> fields;                       // each empty or one value per point

  std::size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_colors() const { return !colors.empty(); }
  void reserve(std::size_t n);
  ScalarField* FindField(const std::string& name);
  const ScalarField* FindField(const std::string& name) const;
  ScalarField& AddField(const std::string& name, PlyType type = PlyType::kFloat32);
  // Throws kBadInput naming `source` when arrays disagree in length.
  void Validate(const std::string& source) const;
};

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

// Reads the "vertex" element of a PLY file (other elements, faces included, are skipped).
// x, y, z are required; nx/ny/nz, red/green/blue (or r/g/b, diffuse_*) are recognised; every
// other vertex property becomes a named scalar field. Errors name the file, and the byte
// offset or line, and what the header promised.
PointCloud ReadPly(const std::filesystem::path& path);
PointCloud ReadPly(std::istream& in, const std::string& name);
// Writes atomically (temporary name, then rename).
void WritePly(const PointCloud& cloud, const std::filesystem::path& path,
              PlyFormat format = PlyFormat::kBinaryLittleEndian);
void WritePly(const PointCloud& cloud, std::ostream& out, PlyFormat format);

// Plain text: "x y z [r g b] [nx ny nz]" per line, '#' comments; columns detected from the
// first data line (3, 6 = xyz+rgb when integer-valued 0-255 else xyz+normal, 9 = xyz rgb normal).
PointCloud ReadXyz(const std::filesystem::path& path);
void WriteXyz(const PointCloud& cloud, const std::filesystem::path& path);

// PCD: all three encodings (ascii, binary, binary_compressed) are read by our own strict
// parser; writing goes through PCL (binary_compressed). x y z, normal_x.., rgb/rgba, and the
// other single-valued fields as scalar fields; points with a NaN coordinate are dropped.
PointCloud ReadPcd(const std::filesystem::path& path);
void WritePcd(const PointCloud& cloud, const std::filesystem::path& path);

// By extension: .ply, .pcd, .xyz/.txt/.pts.
PointCloud ReadPointCloud(const std::filesystem::path& path);
void WritePointCloud(const PointCloud& cloud, const std::filesystem::path& path);

// ASPRS LAS 1.4, point data format 2 (positions at 0.1 mm, colour as 16-bit, an "intensity"
// field when the cloud has one), written atomically. (LAS is read by eval's reference readers.)
void WriteLas(const PointCloud& cloud, const std::filesystem::path& path);

}  // namespace metricsfm
