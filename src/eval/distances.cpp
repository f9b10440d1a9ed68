// Cloud-to-cloud nearest-neighbour distances by a k-d tree (PCL's FLANN wrapper), queried on
// several threads (FLANN searches are read-only on a built index), and their statistics.
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "eval_internal.hpp"
#include "metricsfm/eval.hpp"

namespace metricsfm {

int ThreadCount(int threads) {
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t, std::size_t, int)>& body) {
  const int t = std::max(1, std::min<int>(ThreadCount(threads), static_cast<int>((n + 1023) / 1024)));
  if (t == 1) {
    body(0, n, 0);
    return;
  }
  std::vector<std::thread> pool;
  const std::size_t chunk = (n + static_cast<std::size_t>(t) - 1) / static_cast<std::size_t>(t);
  for (int i = 0; i < t; ++i) {
    const std::size_t a = std::min(n, chunk * static_cast<std::size_t>(i)), b = std::min(n, a + chunk);
    pool.emplace_back(body, a, b, i);
  }
  for (auto& th : pool) th.join();
}

struct KdTree::Impl {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree{false};  // unsorted results: we only ask for k = 1 or few
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
};

KdTree::KdTree(const std::vector<Eigen::Vector3f>& points) : impl_(std::make_unique<Impl>()) {
  impl_->cloud->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    (*impl_->cloud)[i] = pcl::PointXYZ(points[i].x(), points[i].y(), points[i].z());
  if (!points.empty()) impl_->tree.setInputCloud(impl_->cloud);
}
KdTree::~KdTree() = default;

std::size_t KdTree::size() const { return impl_->cloud->size(); }

int KdTree::Nearest(const Eigen::Vector3f& q, float& squared_distance) const {
  if (impl_->cloud->empty()) return -1;
  // Preallocated per call on the stack: FLANN writes into the vectors we pass.
  thread_local std::vector<int> index(1);
  thread_local std::vector<float> dist(1);
  index.resize(1);
  dist.resize(1);
  if (impl_->tree.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, index, dist) < 1) return -1;
  squared_distance = dist[0];
  return index[0];
}

std::vector<float> NearestDistances(const std::vector<Eigen::Vector3f>& queries,
                                    const std::vector<Eigen::Vector3f>& target, int threads) {
  std::vector<float> out(queries.size(), std::numeric_limits<float>::infinity());
  if (target.empty()) return out;
  const KdTree tree(target);
  ParallelFor(queries.size(), threads, [&](std::size_t a, std::size_t b, int) {
    float d2 = 0;
    for (std::size_t i = a; i < b; ++i)
      if (tree.Nearest(queries[i], d2) >= 0) out[i] = std::sqrt(d2);
  });
  return out;
}

DistanceStats Summarize(std::vector<float> d) {
  DistanceStats s;
  s.count = d.size();
  if (d.empty()) return s;
  double sum = 0, sum2 = 0;
  for (float x : d) {
    sum += x;
    sum2 += static_cast<double>(x) * x;
  }
  s.mean = sum / static_cast<double>(d.size());
  s.rms = std::sqrt(sum2 / static_cast<double>(d.size()));
  auto quantile = [&](double q) {
    const auto k = static_cast<std::size_t>(std::min<double>(static_cast<double>(d.size() - 1), std::floor(q * static_cast<double>(d.size() - 1) + 0.5)));
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    return static_cast<double>(d[k]);
  };
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  s.max = *std::max_element(d.begin(), d.end());
  return s;
}

}  // namespace metricsfm
