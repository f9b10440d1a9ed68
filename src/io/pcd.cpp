// PCD writing through PCL (binary_compressed). Reading is ours (pcd_read.cpp). Only this file
// includes PCL in io.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cstring>

#include "metricsfm/error.hpp"
#include "metricsfm/io/point_cloud.hpp"

namespace metricsfm {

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
