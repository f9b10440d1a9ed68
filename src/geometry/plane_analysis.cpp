// The plane analysis: PCL normals and region growing stay inside this file.
#include "metricsfm/geometry/plane_analysis.hpp"

#include <pcl/features/normal_3d_omp.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/region_growing.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "metricsfm/error.hpp"
#include "metricsfm/stopwatch.hpp"
#include "metricsfm/threads.hpp"

namespace metricsfm::geometry {
namespace {

// PCL's region growing searches the k nearest neighbours of every point one after another;
// the search is read-only, so it is spread over the threads here (the growing itself is serial).
class ParallelRegionGrowing : public pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> {
 public:
  int threads = 1;

 protected:
  void findPointNeighbours() override {
    const int n = static_cast<int>(input_->size());
    point_neighbours_.assign(static_cast<std::size_t>(n), pcl::Indices());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 2048)
    for (int i = 0; i < n; ++i) {
      pcl::Indices nb;
      std::vector<float> d2;
      search_->nearestKSearch((*input_)[static_cast<std::size_t>(i)], static_cast<int>(neighbour_number_), nb, d2);
      point_neighbours_[static_cast<std::size_t>(i)].swap(nb);
    }
  }
};

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const std::vector<Eigen::Vector3f>& pts) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) (*cloud)[i] = pcl::PointXYZ(pts[i].x(), pts[i].y(), pts[i].z());
  cloud->width = static_cast<std::uint32_t>(pts.size());
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

struct VoxelKey {
  std::int64_t x, y, z;
  int point;
};

// Throws kBadInput unless there are more than k finite points.
void RequireEnoughPoints(std::size_t total, std::size_t finite, int k, const std::string& where) {
  if (total == 0) throw Error(ErrorKind::kBadInput, where + ": the point cloud is empty");
  if (finite == 0)
    throw Error(ErrorKind::kBadInput, where + ": none of the " + std::to_string(total) +
                                          " points has finite coordinates (all NaN or infinite)");
  if (static_cast<int>(finite) <= k)
    throw Error(ErrorKind::kBadInput, where + ": only " + std::to_string(finite) +
                                          " finite points, too few to find planes (need more than " +
                                          std::to_string(k) + ")");
}

// Voxel grid anchored at the lower corner of the finite points, so that scaling the cloud
// scales the grid with it. Each voxel holds the mean of its points. Fills a.voxels and
// a.point_voxel (voxels in the order of their integer coordinates).
void Voxelise(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& finite, PlaneAnalysis& a) {
  Eigen::Vector3f lo = points[static_cast<std::size_t>(finite[0])];
  for (int i : finite) lo = lo.cwiseMin(points[static_cast<std::size_t>(i)]);
  std::vector<VoxelKey> keys(finite.size());
  const double inv = 1.0 / a.voxel;
  for (std::size_t j = 0; j < finite.size(); ++j) {
    const Eigen::Vector3f d = points[static_cast<std::size_t>(finite[j])] - lo;
    keys[j] = {static_cast<std::int64_t>(std::floor(d.x() * inv)), static_cast<std::int64_t>(std::floor(d.y() * inv)),
               static_cast<std::int64_t>(std::floor(d.z() * inv)), finite[j]};
  }
  std::sort(keys.begin(), keys.end(), [](const VoxelKey& l, const VoxelKey& r) {
    return l.x != r.x ? l.x < r.x : l.y != r.y ? l.y < r.y : l.z < r.z;
  });
  a.point_voxel.assign(points.size(), -1);
  for (std::size_t j = 0; j < keys.size();) {
    std::size_t e = j;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const int v = static_cast<int>(a.voxels.size());
    while (e < keys.size() && keys[e].x == keys[j].x && keys[e].y == keys[j].y && keys[e].z == keys[j].z) {
      sum += points[static_cast<std::size_t>(keys[e].point)].cast<double>();
      a.point_voxel[static_cast<std::size_t>(keys[e].point)] = v;
      ++e;
    }
    a.voxels.push_back((sum / static_cast<double>(e - j)).cast<float>());
    j = e;
  }
}

// Normals and curvature (PCL, OpenMP) from the k nearest voxels; fills a.voxel_normals. Where
// the neighbourhood is undefined the PCL normal is zeroed (a zero normal never passes region
// growing's smoothness test) and a.voxel_normals holds NaN.
pcl::PointCloud<pcl::Normal>::Ptr VoxelNormals(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud,
                                                const pcl::search::KdTree<pcl::PointXYZ>::Ptr& tree, int k,
                                                int threads, PlaneAnalysis& a) {
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNumberOfThreads(static_cast<unsigned>(threads));
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setKSearch(k);
  ne.compute(*normals);
  a.voxel_normals.resize(a.voxels.size());
  for (std::size_t i = 0; i < normals->size(); ++i) {
    auto& n = (*normals)[i];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.curvature)) {
      n.normal_x = n.normal_y = n.normal_z = 0;
      n.curvature = 1;
      a.voxel_normals[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    } else {
      a.voxel_normals[i] = Eigen::Vector3f(n.normal_x, n.normal_y, n.normal_z);
    }
  }
  return normals;
}

// Region growing over the voxels; the regions largest first (ties: by first voxel).
std::vector<pcl::PointIndices> GrowRegions(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud,
                                           const pcl::search::KdTree<pcl::PointXYZ>::Ptr& tree,
                                           const pcl::PointCloud<pcl::Normal>::Ptr& normals,
                                           const PlaneAnalysisOptions& opt, int threads) {
  ParallelRegionGrowing rg;
  rg.threads = threads;
  rg.setMinClusterSize(static_cast<pcl::uindex_t>(std::max(3, opt.min_region_voxels)));
  rg.setMaxClusterSize(std::numeric_limits<pcl::uindex_t>::max());
  rg.setSearchMethod(tree);
  rg.setNumberOfNeighbours(static_cast<unsigned>(opt.k_neighbors));
  rg.setInputCloud(cloud);
  rg.setInputNormals(normals);
  rg.setSmoothnessThreshold(static_cast<float>(opt.smoothness_deg * M_PI / 180.0));
  rg.setCurvatureThreshold(static_cast<float>(opt.curvature));
  std::vector<pcl::PointIndices> clusters;
  rg.extract(clusters);
  std::sort(clusters.begin(), clusters.end(), [](const pcl::PointIndices& l, const pcl::PointIndices& r) {
    if (l.indices.size() != r.indices.size()) return l.indices.size() > r.indices.size();
    return l.indices.front() < r.indices.front();
  });
  return clusters;
}

// a.regions and a.voxel_region from the clusters, each with its PCA plane.
void FitRegions(const std::vector<pcl::PointIndices>& clusters, PlaneAnalysis& a) {
  a.voxel_region.assign(a.voxels.size(), -1);
  a.regions.resize(clusters.size());
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    PlaneRegion& r = a.regions[c];
    pts.clear();
    for (int v : clusters[c].indices) {
      r.voxels.push_back(v);
      a.voxel_region[static_cast<std::size_t>(v)] = static_cast<int>(c);
      pts.push_back(a.voxels[static_cast<std::size_t>(v)].cast<double>());
    }
    FitPlane(pts, r);
  }
}

}  // namespace


std::vector<int> FiniteIndices(const std::vector<Eigen::Vector3f>& points) {
  std::vector<int> idx;
  idx.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite()) idx.push_back(static_cast<int>(i));
  return idx;
}

double PointSpacing(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& finite, int threads) {
  // Exact nearest neighbours of a sample of query points, found among the points of the 27 grid
  // cells around each query: one pass over the cloud fills only the cells next to a query, so
  // the cost is linear and nothing like a tree over all points is built. The cell starts at
  // 1/256 of the cloud's robust diagonal and grows until most queries find a neighbour within
  // one cell (then no closer point can lie outside the 27 cells).
  constexpr std::size_t kQueries = 4000;
  const std::size_t n = finite.size();
  if (n < 2) return 0;
  const std::size_t q = std::min(n, kQueries);
  std::vector<Eigen::Vector3f> query(q);
  for (std::size_t i = 0; i < q; ++i) query[i] = points[static_cast<std::size_t>(finite[i * n / q])];
  Eigen::Vector3f lo, hi;
  for (int d = 0; d < 3; ++d) {
    std::vector<float> v(q);
    for (std::size_t i = 0; i < q; ++i) v[i] = query[i](d);
    std::sort(v.begin(), v.end());
    lo(d) = v[q / 100];
    hi(d) = v[q - 1 - q / 100];
  }
  double cell = (hi - lo).norm() / 256.0;
  if (!(cell > 0)) cell = 1e-30 + (hi - lo).cwiseAbs().maxCoeff();
  auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return (static_cast<std::uint64_t>(x) * 73856093u) ^ (static_cast<std::uint64_t>(y) * 19349663u) ^
           (static_cast<std::uint64_t>(z) * 83492791u);
  };
  for (int attempt = 0; attempt < 8 && cell > 0 && std::isfinite(cell); ++attempt, cell *= 4) {
    const double inv = 1.0 / cell;
    auto ci = [&](const Eigen::Vector3f& p, int d) { return static_cast<std::int64_t>(std::floor(p(d) * inv)); };
    std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3f>> buckets;
    for (const auto& p : query) {
      const std::int64_t x = ci(p, 0), y = ci(p, 1), z = ci(p, 2);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) buckets.emplace(key(x + dx, y + dy, z + dz), std::vector<Eigen::Vector3f>());
    }
    for (int i : finite) {
      const auto& p = points[static_cast<std::size_t>(i)];
      auto it = buckets.find(key(ci(p, 0), ci(p, 1), ci(p, 2)));
      if (it != buckets.end()) it->second.push_back(p);
    }
    std::vector<double> nn(q, std::numeric_limits<double>::infinity());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 64)
    for (int j = 0; j < static_cast<int>(q); ++j) {
      const auto& p = query[static_cast<std::size_t>(j)];
      const std::int64_t x = ci(p, 0), y = ci(p, 1), z = ci(p, 2);
      float best = std::numeric_limits<float>::infinity();
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = buckets.find(key(x + dx, y + dy, z + dz));
            if (it == buckets.end()) continue;
            for (const auto& o : it->second) {
              const float d2 = (o - p).squaredNorm();
              if (d2 > 0 && d2 < best) best = d2;  // duplicated points are common in fused clouds
            }
          }
      if (std::sqrt(best) <= cell) nn[static_cast<std::size_t>(j)] = std::sqrt(best);
    }
    std::size_t valid = 0;
    for (double v : nn) valid += std::isfinite(v);
    if (valid * 10 < q * 7) continue;  // too many queries without a neighbour within one cell
    std::nth_element(nn.begin(), nn.begin() + static_cast<long>(q / 2), nn.end());
    return nn[q / 2];
  }
  return 0;
}

void FitPlane(const std::vector<Eigen::Vector3d>& pts, PlaneRegion& region) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= std::max<std::size_t>(1, pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  cov /= std::max<std::size_t>(1, pts.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  region.centroid = mean;
  region.eigenvalues = es.eigenvalues().cwiseMax(0.0);
  region.axes = es.eigenvectors();
  region.normal = es.eigenvectors().col(0).normalized();
}

double ConvexHullArea(std::vector<Eigen::Vector2d> p) {
  if (p.size() < 3) return 0;
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);  // the chain ends where it began
  return std::abs(PolygonArea(hull));
}

double PolygonArea(const std::vector<Eigen::Vector2d>& polygon) {
  double twice = 0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Eigen::Vector2d &p = polygon[k], &q = polygon[(k + 1) % polygon.size()];
    twice += p.x() * q.y() - q.x() * p.y();
  }
  return twice / 2;
}

Eigen::Vector2d PolygonCentroid(const std::vector<Eigen::Vector2d>& polygon) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), mean = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Eigen::Vector2d &p = polygon[k], &q = polygon[(k + 1) % polygon.size()];
    sum += (p.x() * q.y() - q.x() * p.y()) * (p + q);
    mean += p / static_cast<double>(polygon.size());
  }
  const double area = PolygonArea(polygon);
  return std::abs(area) > 1e-12 ? Eigen::Vector2d(sum / (6 * area)) : mean;
}

PlaneAnalysis AnalysePlanes(const std::vector<Eigen::Vector3f>& points, const PlaneAnalysisOptions& opt,
                            const std::string& where) {
  const int threads = EffectiveThreads(opt.threads);
  PlaneAnalysis a;
  const std::vector<int> finite = FiniteIndices(points);
  a.finite_points = finite.size();
  RequireEnoughPoints(points.size(), finite.size(), opt.k_neighbors, where);
  Stopwatch step;
  a.spacing = PointSpacing(points, finite, threads);
  a.t_spacing = step.Seconds();
  step.Restart();
  if (!(a.spacing > 0)) throw Error(ErrorKind::kBadInput, where + ": all points coincide");
  a.voxel = opt.voxel_factor * a.spacing;
  Voxelise(points, finite, a);
  if (static_cast<int>(a.voxels.size()) <= opt.k_neighbors)
    throw Error(ErrorKind::kBadInput, where + ": only " + std::to_string(a.voxels.size()) +
                                          " distinct positions after voxelising, too few to find planes");
  a.t_voxels = step.Seconds();
  step.Restart();
  auto cloud = ToPcl(a.voxels);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  const auto normals = VoxelNormals(cloud, tree, opt.k_neighbors, threads, a);
  a.t_normals = step.Seconds();
  step.Restart();
  const std::vector<pcl::PointIndices> clusters = GrowRegions(cloud, tree, normals, opt, threads);
  a.t_regions = step.Seconds();
  FitRegions(clusters, a);
  return a;
}

}  // namespace metricsfm::geometry
