// SegmentPlanes: the plane analysis of src/segment/planes.cpp on an aligned cloud, turned into
// per-segment figures over the full-resolution points (PCA plane, class by the angle to up,
// height above the floor, extent, hull area), with the floor and ceiling flagged.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "metricsfm/error.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/segment.hpp"
#include "planes.hpp"

namespace metricsfm {
namespace {

struct Moments {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  std::size_t n = 0;
};

// Interior point of the room: centroid in x-y, middle of the robust height range.
Eigen::Vector3d InteriorPoint(const PointCloud& cloud, const std::vector<int>& finite) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::vector<float> z;
  z.reserve(finite.size());
  for (int i : finite) {
    c += cloud.positions[static_cast<std::size_t>(i)].cast<double>();
    z.push_back(cloud.positions[static_cast<std::size_t>(i)].z());
  }
  c /= static_cast<double>(finite.size());
  std::sort(z.begin(), z.end());
  c.z() = 0.5 * (z[z.size() / 100] + z[z.size() - 1 - z.size() / 100]);
  return c;
}

}  // namespace

const char* SegmentClassName(SegmentClass c) {
  switch (c) {
    case SegmentClass::kHorizontal: return "horizontal";
    case SegmentClass::kVertical: return "vertical";
    case SegmentClass::kOther: return "other";
  }
  return "other";
}

Segmentation SegmentPlanes(const PointCloud& aligned, const SegmentOptions& options) {
  return SegmentPlanes(aligned, options, "segment");
}

Segmentation SegmentPlanes(const PointCloud& aligned, const SegmentOptions& options, const std::string& source) {
  planes::AnalysisOptions ao;
  ao.k_neighbors = options.k_neighbors;
  ao.voxel_factor = options.voxel_factor;
  ao.smoothness_deg = options.smoothness_deg;
  ao.curvature = options.curvature;
  ao.min_region_voxels = options.min_segment_voxels;
  ao.threads = options.threads;
  const planes::Analysis a = planes::Analyse(aligned.positions, ao, source);

  Segmentation seg;
  seg.point_spacing = a.spacing;
  seg.voxel_size = a.voxel;
  const std::size_t n = aligned.size();
  seg.labels.assign(n, -1);

  // Per-point labels through the voxels; moments of each segment's full-resolution points.
  const std::size_t R = a.regions.size();
  std::vector<Moments> mom(R);
  for (std::size_t i = 0; i < n; ++i) {
    const int v = a.point_voxel[i];
    if (v < 0) continue;
    const int r = a.voxel_region[static_cast<std::size_t>(v)];
    if (r < 0) continue;
    seg.labels[i] = r;
    const Eigen::Vector3d p = aligned.positions[i].cast<double>();
    auto& m = mom[static_cast<std::size_t>(r)];
    m.sum += p;
    m.outer += p * p.transpose();
    ++m.n;
  }

  const std::vector<int> finite = planes::FiniteIndices(aligned.positions);
  const Eigen::Vector3d interior = InteriorPoint(aligned, finite);
  const double cos_h = std::cos(options.horizontal_deg * M_PI / 180.0);
  const double sin_v = std::sin(options.horizontal_deg * M_PI / 180.0);

  seg.segments.resize(R);
  std::vector<Eigen::Matrix3d> axes(R);
  for (std::size_t r = 0; r < R; ++r) {
    PlaneSegment& s = seg.segments[r];
    const Moments& m = mom[r];
    s.id = static_cast<int>(r);
    s.num_points = m.n;
    const Eigen::Vector3d mean = m.sum / static_cast<double>(m.n);
    const Eigen::Matrix3d cov = m.outer / static_cast<double>(m.n) - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    axes[r] = es.eigenvectors();
    Eigen::Vector3d nrm = es.eigenvectors().col(0).normalized();
    s.thickness = std::sqrt(std::max(0.0, es.eigenvalues()(0)));
    s.centroid = mean;
    s.height = mean.z();
    const double up = std::abs(nrm.z());
    if (up >= cos_h) {
      s.kind = SegmentClass::kHorizontal;
      if (nrm.z() < 0) nrm = -nrm;
    } else {
      s.kind = up <= sin_v ? SegmentClass::kVertical : SegmentClass::kOther;
      if (nrm.dot(interior - mean) < 0) nrm = -nrm;
    }
    s.normal = nrm;
  }

  // Second pass: height spread, extent along the PCA axes and hull area in the plane.
  std::vector<std::vector<Eigen::Vector2d>> proj(R);
  std::vector<Eigen::Vector3d> lo(R, Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()));
  std::vector<Eigen::Vector3d> hi(R, -Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()));
  std::vector<double> var_z(R, 0.0);
  for (std::size_t r = 0; r < R; ++r) proj[r].reserve(mom[r].n);
  for (std::size_t i = 0; i < n; ++i) {
    const int l = seg.labels[i];
    if (l < 0) continue;
    const auto r = static_cast<std::size_t>(l);
    const Eigen::Vector3d d = aligned.positions[i].cast<double>() - seg.segments[r].centroid;
    const Eigen::Vector3d q = axes[r].transpose() * d;  // ascending eigenvalue order
    lo[r] = lo[r].cwiseMin(q);
    hi[r] = hi[r].cwiseMax(q);
    proj[r].emplace_back(q(1), q(2));
    var_z[r] += d.z() * d.z();
  }
  for (std::size_t r = 0; r < R; ++r) {
    PlaneSegment& s = seg.segments[r];
    const Eigen::Vector3d len = hi[r] - lo[r];
    s.extent = Eigen::Vector3d(len(2), len(1), len(0));
    s.height_spread = std::sqrt(var_z[r] / static_cast<double>(std::max<std::size_t>(1, s.num_points)));
    s.area = planes::ConvexHullArea(std::move(proj[r]));
  }

  // Floor: horizontal segments at height ~0. Ceiling: the highest large horizontal segment above
  // min_ceiling_height, and those level with it.
  const double tol_base = 3.0 * a.voxel;
  double max_area = 0;
  for (const auto& s : seg.segments)
    if (s.kind == SegmentClass::kHorizontal) max_area = std::max(max_area, s.area);
  int top = -1;
  for (const auto& s : seg.segments) {
    if (s.kind != SegmentClass::kHorizontal || s.area < options.ceiling_min_area_ratio * max_area) continue;
    if (s.height <= std::max(options.min_ceiling_height, tol_base)) continue;
    if (top < 0 || s.height > seg.segments[static_cast<std::size_t>(top)].height) top = s.id;
  }
  double ceil_w = 0, ceil_h = 0;
  for (auto& s : seg.segments) {
    if (s.kind != SegmentClass::kHorizontal) continue;
    const double tol = std::max(tol_base, 2.0 * s.height_spread);
    s.is_floor = std::abs(s.height) <= tol;
    if (top >= 0 && std::abs(s.height - seg.segments[static_cast<std::size_t>(top)].height) <= tol && !s.is_floor) {
      s.is_ceiling = true;
      ceil_w += s.area;
      ceil_h += s.area * s.height;
    }
  }
  if (ceil_w > 0) seg.ceiling_height = ceil_h / ceil_w;

  // Per-point normals from the voxels: horizontal ones up (down on the ceiling), others inward.
  seg.point_normals.assign(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  const double ceiling_zone = seg.ceiling_height ? *seg.ceiling_height - tol_base : std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const int v = a.point_voxel[i];
    if (v < 0) continue;
    Eigen::Vector3f nv = a.voxel_normals[static_cast<std::size_t>(v)];
    if (!nv.allFinite()) continue;
    const Eigen::Vector3f p = aligned.positions[i];
    if (std::abs(nv.z()) >= cos_h) {
      const bool down = p.z() >= ceiling_zone;
      if ((nv.z() < 0) != down) nv = -nv;
    } else if (nv.cast<double>().dot(interior - p.cast<double>()) < 0) {
      nv = -nv;
    }
    seg.point_normals[i] = nv;
  }
  return seg;
}

PointCloud SegmentsCloud(const PointCloud& aligned, const Segmentation& segmentation) {
  PointCloud out;
  out.positions = aligned.positions;
  out.normals = aligned.normals;
  const std::size_t n = aligned.size();
  out.colors.resize(n);
  ScalarField& seg_field = out.AddField("segment", PlyType::kInt32);
  ScalarField& cls_field = out.AddField("class", PlyType::kInt8);
  seg_field.values.resize(n);
  cls_field.values.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int l = i < segmentation.labels.size() ? segmentation.labels[i] : -1;
    seg_field.values[i] = l;
    if (l < 0) {
      out.colors[i] = {128, 128, 128};
      cls_field.values[i] = -1;
      continue;
    }
    const PlaneSegment& s = segmentation.segments[static_cast<std::size_t>(l)];
    cls_field.values[i] = static_cast<int>(s.kind);
    // A colour per id from a multiplicative hash; floor and ceiling keep fixed colours.
    std::uint32_t h = static_cast<std::uint32_t>(l + 1) * 2654435761u;
    std::array<std::uint8_t, 3> c{static_cast<std::uint8_t>(64 + (h >> 24) % 192),
                                  static_cast<std::uint8_t>(64 + (h >> 16) % 192),
                                  static_cast<std::uint8_t>(64 + (h >> 8) % 192)};
    if (s.is_floor) c = {40, 160, 40};
    if (s.is_ceiling) c = {60, 60, 220};
    out.colors[i] = c;
  }
  return out;
}

}  // namespace metricsfm
