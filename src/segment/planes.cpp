#include "planes.hpp"

#include <pcl/features/normal_3d_omp.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/region_growing.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <thread>

#include "metricsfm/error.hpp"

namespace metricsfm::planes {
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

}  // namespace

int ThreadCount(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

std::vector<int> FiniteIndices(const std::vector<Eigen::Vector3f>& points) {
  std::vector<int> idx;
  idx.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite()) idx.push_back(static_cast<int>(i));
  return idx;
}

double PointSpacing(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& finite, int threads) {
  // The tree holds at most kTreePoints; a thinner subset of a surface has its neighbours
  // sqrt(N / m) times farther away, which undoes the thinning.
  constexpr std::size_t kTreePoints = 250000, kQueries = 4000;
  const std::size_t n = finite.size();
  if (n < 2) return 0;
  const std::size_t m = std::min(n, kTreePoints);
  std::vector<Eigen::Vector3f> subset(m);
  for (std::size_t i = 0; i < m; ++i) subset[i] = points[static_cast<std::size_t>(finite[i * n / m])];
  auto cloud = ToPcl(subset);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  const std::size_t q = std::min(m, kQueries);
  std::vector<float> nn(q, 0.0f);
  const int k = std::min<int>(8, static_cast<int>(m));
#pragma omp parallel for num_threads(threads)
  for (int i = 0; i < static_cast<int>(q); ++i) {
    pcl::Indices nb;
    std::vector<float> d2;
    tree.nearestKSearch((*cloud)[static_cast<std::size_t>(i) * m / q], k, nb, d2);
    // The first neighbour at a non-zero distance (duplicated points are common in fused clouds).
    float d = 0;
    for (float v : d2)
      if (v > 0) {
        d = std::sqrt(v);
        break;
      }
    nn[static_cast<std::size_t>(i)] = d;
  }
  std::vector<float> pos;
  for (float v : nn)
    if (v > 0) pos.push_back(v);
  if (pos.empty()) return 0;
  std::nth_element(pos.begin(), pos.begin() + static_cast<long>(pos.size() / 2), pos.end());
  return pos[pos.size() / 2] * std::sqrt(static_cast<double>(m) / static_cast<double>(n));
}

void FitPlane(const std::vector<Eigen::Vector3d>& pts, Region& region) {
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
  double area = 0;
  for (std::size_t i = 0; i + 1 < k; ++i) area += hull[i].x() * hull[i + 1].y() - hull[i + 1].x() * hull[i].y();
  return std::abs(area) / 2;
}

Analysis Analyse(const std::vector<Eigen::Vector3f>& points, const AnalysisOptions& opt, const std::string& where) {
  const int threads = ThreadCount(opt.threads);
  Analysis a;
  const std::vector<int> finite = FiniteIndices(points);
  a.finite_points = finite.size();
  if (points.empty()) throw Error(ErrorKind::kBadInput, where + ": the point cloud is empty");
  if (finite.empty())
    throw Error(ErrorKind::kBadInput, where + ": none of the " + std::to_string(points.size()) +
                                          " points has finite coordinates (all NaN or infinite)");
  if (static_cast<int>(finite.size()) <= opt.k_neighbors)
    throw Error(ErrorKind::kBadInput, where + ": only " + std::to_string(finite.size()) +
                                          " finite points, too few to find planes (need more than " +
                                          std::to_string(opt.k_neighbors) + ")");
  a.spacing = PointSpacing(points, finite, threads);
  if (!(a.spacing > 0)) throw Error(ErrorKind::kBadInput, where + ": all points coincide");
  a.voxel = opt.voxel_factor * a.spacing;

  // Voxel grid anchored at the lower corner of the finite points, so that scaling the cloud
  // scales the grid with it. Each voxel holds the mean of its points.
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
  if (static_cast<int>(a.voxels.size()) <= opt.k_neighbors)
    throw Error(ErrorKind::kBadInput, where + ": only " + std::to_string(a.voxels.size()) +
                                          " distinct positions after voxelising, too few to find planes");

  // Normals and curvature (PCL, OpenMP) from the k nearest voxels.
  auto cloud = ToPcl(a.voxels);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNumberOfThreads(static_cast<unsigned>(threads));
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setKSearch(opt.k_neighbors);
  ne.compute(*normals);
  a.voxel_normals.resize(a.voxels.size());
  for (std::size_t i = 0; i < normals->size(); ++i) {
    auto& n = (*normals)[i];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.curvature)) {
      // Undefined neighbourhood: a zero normal never passes the smoothness test.
      n.normal_x = n.normal_y = n.normal_z = 0;
      n.curvature = 1;
      a.voxel_normals[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    } else {
      a.voxel_normals[i] = Eigen::Vector3f(n.normal_x, n.normal_y, n.normal_z);
    }
  }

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

  a.voxel_region.assign(a.voxels.size(), -1);
  a.regions.resize(clusters.size());
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    Region& r = a.regions[c];
    pts.clear();
    for (int v : clusters[c].indices) {
      r.voxels.push_back(v);
      a.voxel_region[static_cast<std::size_t>(v)] = static_cast<int>(c);
      pts.push_back(a.voxels[static_cast<std::size_t>(v)].cast<double>());
    }
    FitPlane(pts, r);
  }
  return a;
}

}  // namespace metricsfm::planes
