// PCD through PCL's reader and writer (all three encodings). Only this file includes PCL in io.
// Points with a non-finite coordinate are dropped on reading: PCL uses NaN for "no return" in
// organised scans, so they are not errors there.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstring>

#include "metricsfm/error.hpp"
#include "metricsfm/io/point_cloud.hpp"

namespace metricsfm {
namespace {

double FieldValue(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: return *p;
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

PlyType PlyTypeOf(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: return PlyType::kInt8;
    case pcl::PCLPointField::UINT8: return PlyType::kUInt8;
    case pcl::PCLPointField::INT16: return PlyType::kInt16;
    case pcl::PCLPointField::UINT16: return PlyType::kUInt16;
    case pcl::PCLPointField::INT32: return PlyType::kInt32;
    case pcl::PCLPointField::UINT32: return PlyType::kUInt32;
    case pcl::PCLPointField::FLOAT64: return PlyType::kFloat64;
    default: return PlyType::kFloat32;
  }
}

}  // namespace

PointCloud ReadPcd(const std::filesystem::path& path) {
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  int rc = -1;
  try {
    rc = reader.read(path.string(), blob);
  } catch (const std::exception& e) {
    ThrowBadInput(path.string(), "", std::string("PCD reader: ") + e.what());
  }
  if (rc < 0) ThrowBadInput(path.string(), "", "PCL cannot read this PCD file (corrupt or truncated)");
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (blob.data.size() < n * blob.point_step)
    ThrowBadInput(path.string(), "", "PCD data shorter than its header says");

  const pcl::PCLPointField* xyz[3] = {nullptr, nullptr, nullptr};
  const pcl::PCLPointField* nrm[3] = {nullptr, nullptr, nullptr};
  const pcl::PCLPointField* rgb = nullptr;
  std::vector<const pcl::PCLPointField*> others;
  for (const auto& f : blob.fields) {
    if (f.offset + pcl::getFieldSize(f.datatype) * std::max<std::uint32_t>(f.count, 1) > blob.point_step)
      ThrowBadInput(path.string(), "header", "field '" + f.name + "' lies outside the point record");
    const char* axes[3] = {"x", "y", "z"};
    const char* normals[3] = {"normal_x", "normal_y", "normal_z"};
    bool used = false;
    for (int k = 0; k < 3; ++k) {
      if (f.name == axes[k]) { xyz[k] = &f; used = true; }
      if (f.name == normals[k]) { nrm[k] = &f; used = true; }
    }
    if (f.name == "rgb" || f.name == "rgba") { rgb = &f; used = true; }
    if (!used && f.name != "_" && f.count == 1) others.push_back(&f);
  }
  if (!xyz[0] || !xyz[1] || !xyz[2]) ThrowBadInput(path.string(), "header", "PCD has no x, y, z fields");

  PointCloud cloud;
  const bool has_normals = nrm[0] && nrm[1] && nrm[2];
  std::vector<ScalarField*> fields;
  for (const auto* f : others) cloud.AddField(f->name, PlyTypeOf(f->datatype));
  for (auto& f : cloud.fields) fields.push_back(&f);  // after all additions: no reallocation
  cloud.positions.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* rec = blob.data.data() + i * blob.point_step;
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k) p[k] = static_cast<float>(FieldValue(rec + xyz[k]->offset, xyz[k]->datatype));
    if (!p.allFinite()) continue;
    cloud.positions.push_back(p);
    if (has_normals) {
      Eigen::Vector3f q;
      for (int k = 0; k < 3; ++k) q[k] = static_cast<float>(FieldValue(rec + nrm[k]->offset, nrm[k]->datatype));
      cloud.normals.push_back(q);
    }
    if (rgb) {
      std::uint32_t packed;  // PCL packs colour as 0x00RRGGBB in a float or uint32
      std::memcpy(&packed, rec + rgb->offset, 4);
      cloud.colors.push_back({static_cast<std::uint8_t>((packed >> 16) & 0xff), static_cast<std::uint8_t>((packed >> 8) & 0xff),
                              static_cast<std::uint8_t>(packed & 0xff)});
    }
    for (std::size_t k = 0; k < others.size(); ++k)
      fields[k]->values.push_back(FieldValue(rec + others[k]->offset, others[k]->datatype));
  }
  return cloud;
}

void WritePcd(const PointCloud& cloud, const std::filesystem::path& path) {
  cloud.Validate(path.string());
  pcl::PCLPointCloud2 blob;
  auto add = [&](const std::string& name, std::uint8_t type) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = blob.point_step;
    f.datatype = type;
    f.count = 1;
    blob.fields.push_back(f);
    blob.point_step += pcl::getFieldSize(type);
  };
  for (const char* n : {"x", "y", "z"}) add(n, pcl::PCLPointField::FLOAT32);
  if (cloud.has_normals()) for (const char* n : {"normal_x", "normal_y", "normal_z"}) add(n, pcl::PCLPointField::FLOAT32);
  if (cloud.has_colors()) add("rgb", pcl::PCLPointField::FLOAT32);
  std::vector<const ScalarField*> fields;
  for (const auto& f : cloud.fields)
    if (!f.values.empty()) { fields.push_back(&f); add(f.name, pcl::PCLPointField::FLOAT64); }
  blob.width = static_cast<std::uint32_t>(cloud.size());
  blob.height = 1;
  blob.is_dense = true;
  blob.row_step = blob.point_step * blob.width;
  blob.data.resize(blob.row_step);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::uint8_t* rec = blob.data.data() + i * blob.point_step;
    std::size_t k = 0;
    std::memcpy(rec + blob.fields[k].offset, cloud.positions[i].data(), 12);
    k += 3;
    if (cloud.has_normals()) { std::memcpy(rec + blob.fields[k].offset, cloud.normals[i].data(), 12); k += 3; }
    if (cloud.has_colors()) {
      const auto& c = cloud.colors[i];
      const std::uint32_t packed = (std::uint32_t(c[0]) << 16) | (std::uint32_t(c[1]) << 8) | c[2];
      std::memcpy(rec + blob.fields[k].offset, &packed, 4);
      ++k;
    }
    for (const auto* f : fields) { std::memcpy(rec + blob.fields[k].offset, &f->values[i], 8); ++k; }
  }
  const auto tmp = path.string() + ".tmp";
  if (pcl::PCDWriter().writeBinaryCompressed(tmp, blob) != 0) {
    std::filesystem::remove(tmp);
    throw Error(ErrorKind::kInternal, path.string() + ": PCL could not write the PCD file");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace metricsfm
