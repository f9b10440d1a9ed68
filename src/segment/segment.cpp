// SegmentPlanes: the plane analysis of metricsfm_geometry on an aligned cloud, turned into
// per-segment figures over the full-resolution points (PCA plane, class by the angle to up,
// height above the floor, extent, hull area), with the floor and ceiling flagged.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "metricsfm/error.hpp"
#include "metricsfm/geometry/plane_analysis.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/segment.hpp"
#include "side_cover.hpp"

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
  const auto lo = z.begin() + static_cast<long>(z.size() / 100), hi = z.end() - 1 - static_cast<long>(z.size() / 100);
  std::nth_element(z.begin(), lo, z.end());
  const float zlo = *lo;
  std::nth_element(z.begin(), hi, z.end());
  c.z() = 0.5 * (zlo + *hi);
  return c;
}

// Per region of the analysis: the points whose voxel it holds.
std::vector<std::vector<int>> RegionMembers(const geometry::PlaneAnalysis& a, std::size_t n) {
  std::vector<std::vector<int>> members(a.regions.size());
  for (std::size_t i = 0; i < n; ++i) {
    const int v = a.point_voxel[i];
    if (v < 0) continue;
    const int r = a.voxel_region[static_cast<std::size_t>(v)];
    if (r >= 0) members[static_cast<std::size_t>(r)].push_back(static_cast<int>(i));
  }
  return members;
}

// One region cut into layers along its normal: region growing joins parallel surfaces a voxel
// apart (a table top and its underside share normals). The points' offsets `off` from the
// region's plane (sorted) are binned at `bin`; bins holding under 10 % of the fullest bin's
// count (the edge points that bridge two layers, a row of wall points under the ceiling, the far
// tails of a noisy surface) are left unlabelled, and every run of fuller bins is a layer of its
// own. Stray points of a noisy surface form thin layers of their own: only the layers with at
// least a tenth of the region's biggest one are appended to `layers`.
void AppendRegionLayers(const std::vector<std::pair<double, int>>& off, double bin, std::size_t min_points,
                        std::vector<std::size_t>& hist, std::vector<std::vector<int>>& layers) {
  const double lo = off.front().first;
  const std::size_t bins = std::min<std::size_t>(1 + static_cast<std::size_t>((off.back().first - lo) / bin), 1u << 20);
  hist.assign(bins, 0);
  auto bin_of = [&](double o) { return std::min(bins - 1, static_cast<std::size_t>((o - lo) / bin)); };
  for (const auto& [o, i] : off) ++hist[bin_of(o)];
  const std::size_t full = *std::max_element(hist.begin(), hist.end());
  const std::size_t min_bin = std::max<std::size_t>(2, full / 10);
  std::vector<int> current;
  std::vector<std::vector<int>> region_layers;
  std::size_t last_bin = 0;
  auto flush = [&] {
    if (current.size() >= min_points) region_layers.push_back(current);
    current.clear();
  };
  for (const auto& [o, i] : off) {
    const std::size_t b = bin_of(o);
    if (hist[b] < min_bin) continue;
    if (!current.empty() && b > last_bin + 1) flush();
    current.push_back(i);
    last_bin = b;
  }
  flush();
  std::size_t biggest = 0;
  for (const auto& l : region_layers) biggest = std::max(biggest, l.size());
  for (auto& l : region_layers)
    if (10 * l.size() >= biggest) layers.push_back(std::move(l));
}

// Every region's layers (AppendRegionLayers), offsets binned at a quarter of the point spacing.
std::vector<std::vector<int>> RegionLayers(const PointCloud& aligned, const geometry::PlaneAnalysis& a,
                                           const std::vector<std::vector<int>>& members, std::size_t min_points) {
  std::vector<std::vector<int>> layers;
  std::vector<std::pair<double, int>> off;
  std::vector<std::size_t> hist;
  const double bin = 0.25 * a.spacing;
  for (std::size_t r = 0; r < members.size(); ++r) {
    const Eigen::Vector3d nr = a.regions[r].normal, c = a.regions[r].centroid;
    off.clear();
    for (int i : members[r])
      off.emplace_back(nr.dot(aligned.positions[static_cast<std::size_t>(i)].cast<double>() - c), i);
    if (off.empty()) continue;
    std::sort(off.begin(), off.end());
    AppendRegionLayers(off, bin, min_points, hist, layers);
  }
  return layers;
}

// A layer must be a surface: thinner than one point spacing across is a line of points (the
// row of wall points at a ceiling's edge), not a plane.
void DropLines(const PointCloud& aligned, double spacing, std::vector<std::vector<int>>& layers) {
  std::vector<std::vector<int>> kept;
  for (auto& l : layers) {
    Moments m;
    for (int i : l) {
      const Eigen::Vector3d p = aligned.positions[static_cast<std::size_t>(i)].cast<double>();
      m.sum += p;
      m.outer += p * p.transpose();
    }
    const Eigen::Vector3d mean = m.sum / static_cast<double>(l.size());
    const Eigen::Matrix3d cov = m.outer / static_cast<double>(l.size()) - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov, Eigen::EigenvaluesOnly);
    if (std::sqrt(std::max(0.0, es.eigenvalues()(1))) >= spacing) kept.push_back(std::move(l));
  }
  layers.swap(kept);
}

// Labels seg.labels with the layers (largest first) and returns each one's moments.
std::vector<Moments> LabelLayers(const PointCloud& aligned, std::vector<std::vector<int>>& layers, Segmentation& seg) {
  std::stable_sort(layers.begin(), layers.end(),
                   [](const std::vector<int>& l, const std::vector<int>& r) { return l.size() > r.size(); });
  const std::size_t R = layers.size();
  std::vector<Moments> mom(R);
  for (std::size_t r = 0; r < R; ++r)
    for (int i : layers[r]) {
      seg.labels[static_cast<std::size_t>(i)] = static_cast<int>(r);
      const Eigen::Vector3d p = aligned.positions[static_cast<std::size_t>(i)].cast<double>();
      mom[r].sum += p;
      mom[r].outer += p * p.transpose();
      ++mom[r].n;
    }
  return mom;
}

// The segments' PCA planes, classes and heights from their moments; horizontal normals point
// up, the others into the room (towards `interior`). Returns each one's PCA axes (ascending).
std::vector<Eigen::Matrix3d> DescribeSegments(const std::vector<Moments>& mom, const Eigen::Vector3d& interior,
                                              double cos_h, double sin_v, Segmentation& seg) {
  const std::size_t R = mom.size();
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
  return axes;
}

// Second pass over the points: height spread, extent along the PCA axes and hull area in the plane.
void MeasureSegments(const PointCloud& aligned, const std::vector<Eigen::Matrix3d>& axes,
                     const std::vector<Moments>& mom, Segmentation& seg) {
  const std::size_t R = axes.size(), n = aligned.size();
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
    s.area = geometry::ConvexHullArea(std::move(proj[r]));
  }
}

// The highest horizontal segment above min_ceiling_height whose layer (the segments level with
// it) is extensive and has almost nothing of the cloud above it, or -1.
int SparseCeiling(const PointCloud& aligned, const SegmentOptions& options, double tol_base, double max_area,
                  double max_extent, const Segmentation& seg) {
  std::vector<float> z;  // the cloud's heights, sorted once a layer passes the plan checks
  auto share_above = [&](double height) {
    if (z.empty()) {
      z.reserve(aligned.size());
      for (const auto& p : aligned.positions)
        if (std::isfinite(p.z())) z.push_back(p.z());
      std::sort(z.begin(), z.end());
    }
    return z.empty() ? 1.0 : static_cast<double>(z.end() - std::upper_bound(z.begin(), z.end(), height)) / z.size();
  };
  int best = -1;
  for (const auto& s : seg.segments) {
    if (s.kind != SegmentClass::kHorizontal || s.height <= std::max(options.min_ceiling_height, tol_base)) continue;
    if (best >= 0 && s.height <= seg.segments[static_cast<std::size_t>(best)].height) continue;
    const double tol = std::max(tol_base, 2.0 * s.height_spread);
    // The layer spans a good part of the room in plan: a wardrobe top or a cabinet run does not.
    double layer_area = 0;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
    for (const auto& t : seg.segments)
      if (t.kind == SegmentClass::kHorizontal && std::abs(t.height - s.height) <= tol) {
        layer_area += t.area;
        const Eigen::Vector2d r = Eigen::Vector2d::Constant(0.5 * t.extent[0]);
        lo = lo.cwiseMin(t.centroid.head<2>() - r);
        hi = hi.cwiseMax(t.centroid.head<2>() + r);
      }
    if ((hi - lo).maxCoeff() < options.ceiling_min_plan_span * max_extent || layer_area < options.ceiling_min_sparse_area_ratio * max_area) continue;
    if (share_above(s.height + tol) <= options.ceiling_max_above_share) best = s.id;
  }
  return best;
}

// Floor: horizontal segments at height ~0. Ceiling: the highest large horizontal segment above
// min_ceiling_height, or a higher sparse layer with nothing above it (SparseCeiling), and those
// level with it; seg.ceiling_height their point-weighted height.
void FlagFloorAndCeiling(const PointCloud& aligned, const SegmentOptions& options, double tol_base, Segmentation& seg) {
  double max_area = 0, max_points = 0, max_extent = 0;
  for (const auto& s : seg.segments)
    if (s.kind == SegmentClass::kHorizontal) {
      max_area = std::max(max_area, s.area);
      max_points = std::max(max_points, static_cast<double>(s.num_points));
      max_extent = std::max(max_extent, s.extent[0]);
    }
  int top = -1;
  for (const auto& s : seg.segments) {
    // Large by hull area and by points (a few scattered points can span a large hull).
    if (s.kind != SegmentClass::kHorizontal || s.area < options.ceiling_min_area_ratio * max_area ||
        static_cast<double>(s.num_points) < options.ceiling_min_area_ratio * max_points)
      continue;
    if (s.height <= std::max(options.min_ceiling_height, tol_base)) continue;
    if (top < 0 || s.height > seg.segments[static_cast<std::size_t>(top)].height) top = s.id;
  }
  const int sparse = SparseCeiling(aligned, options, tol_base, max_area, max_extent, seg);
  if (sparse >= 0 && (top < 0 || seg.segments[static_cast<std::size_t>(sparse)].height >
                                     seg.segments[static_cast<std::size_t>(top)].height))
    top = sparse;
  const double top_height = top >= 0 ? seg.segments[static_cast<std::size_t>(top)].height : 0;
  const double top_spread = top >= 0 ? seg.segments[static_cast<std::size_t>(top)].height_spread : 0;
  double ceil_w = 0, ceil_h = 0;
  for (auto& s : seg.segments) {
    if (s.kind != SegmentClass::kHorizontal) continue;
    const double tol = std::max(tol_base, 2.0 * s.height_spread);
    s.is_floor = std::abs(s.height) <= tol;
    // Level with the ceiling: within the two segments' own spreads, at least a voxel (a third of
    // the floor's tolerance: an upper cabinet's top 15 cm below a sparse ceiling is not part of it).
    const double ceil_tol = std::max(tol_base / 3, 2.0 * std::max(s.height_spread, top_spread));
    if (top >= 0 && std::abs(s.height - top_height) <= ceil_tol && !s.is_floor) {
      s.is_ceiling = true;
      ceil_w += static_cast<double>(s.num_points);
      ceil_h += static_cast<double>(s.num_points) * s.height;
    }
  }
  if (ceil_w > 0) seg.ceiling_height = ceil_h / ceil_w;
}

// Per-point normals from the voxels: horizontal ones up (down on the ceiling), others inward.
void OrientPointNormals(const PointCloud& aligned, const geometry::PlaneAnalysis& a, const Eigen::Vector3d& interior,
                        double cos_h, double tol_base, Segmentation& seg) {
  const std::size_t n = aligned.size();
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
  const geometry::PlaneAnalysis a = geometry::AnalysePlanes(
      aligned.positions, geometry::PlaneAnalysisOptionsOf(options, options.voxel_factor, options.min_segment_voxels),
      source);
  Segmentation seg;
  seg.point_spacing = a.spacing;
  seg.voxel_size = a.voxel;
  seg.labels.assign(aligned.size(), -1);
  const std::size_t min_points = static_cast<std::size_t>(std::max(3, options.min_segment_voxels));
  std::vector<std::vector<int>> layers = RegionLayers(aligned, a, RegionMembers(a, aligned.size()), min_points);
  DropLines(aligned, a.spacing, layers);
  const std::vector<Moments> mom = LabelLayers(aligned, layers, seg);

  const std::vector<int> finite = geometry::FiniteIndices(aligned.positions);
  const Eigen::Vector3d interior = InteriorPoint(aligned, finite);
  const double cos_h = std::cos(options.horizontal_deg * M_PI / 180.0);
  const double sin_v = std::sin(options.horizontal_deg * M_PI / 180.0);
  const std::vector<Eigen::Matrix3d> axes = DescribeSegments(mom, interior, cos_h, sin_v, seg);
  MeasureSegments(aligned, axes, mom, seg);
  const double tol_base = 3.0 * a.voxel;
  FlagFloorAndCeiling(aligned, options, tol_base, seg);
  if (options.measure_side_cover) segment_internal::MeasureSideCover(aligned, a.voxel, seg);
  OrientPointNormals(aligned, a, interior, cos_h, tol_base, seg);
  return seg;
}

PointCloud SegmentsCloud(const PointCloud& aligned, const Segmentation& segmentation) {
  PointCloud out;
  out.positions = aligned.positions;
  out.normals = aligned.normals;
  const std::size_t n = aligned.size();
  out.colors.resize(n);
  out.AddField("segment", PlyType::kInt32);
  out.AddField("class", PlyType::kInt8);  // (may move the first field: look both up afterwards)
  ScalarField& seg_field = *out.FindField("segment");
  ScalarField& cls_field = *out.FindField("class");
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
