// Cloud-to-cloud nearest-neighbour distances by a k-d tree of our own (PCL's FLANN wrapper
// costs more per single query than the search itself: vectors and an OpenMP region per call),
// queried on several threads, and their statistics.
#include <algorithm>
#include <cstdint>
#include <limits>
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

// A static 3-d tree: points reordered so that every node owns a contiguous range, split at the
// median of its widest axis, leaves of up to 8 points. Nearest-neighbour search descends to the
// query's leaf first, then visits the far sides only while they can hold a closer point.
struct KdTree::Impl {
  struct Node {
    float split = 0;
    int axis = -1;  // -1: leaf
    std::uint32_t begin = 0, end = 0, left = 0, right = 0;
  };
  std::vector<Eigen::Vector3f> points;
  std::vector<int> index;  // original index of points[i]
  std::vector<Node> nodes;

  // Nodes over ranges of `index` (a permutation of the input), split in place.
  std::uint32_t Build(const std::vector<Eigen::Vector3f>& in, std::uint32_t begin, std::uint32_t end) {
    const auto id = static_cast<std::uint32_t>(nodes.size());
    nodes.push_back({0, -1, begin, end, 0, 0});
    if (end - begin <= 8) return id;
    Eigen::Vector3f lo = in[static_cast<std::size_t>(index[begin])], hi = lo;
    for (std::uint32_t i = begin + 1; i < end; ++i) {
      lo = lo.cwiseMin(in[static_cast<std::size_t>(index[i])]);
      hi = hi.cwiseMax(in[static_cast<std::size_t>(index[i])]);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(index.begin() + begin, index.begin() + mid, index.begin() + end,
                     [&](int a, int b) { return in[static_cast<std::size_t>(a)][axis] < in[static_cast<std::size_t>(b)][axis]; });
    nodes[id].axis = axis;
    nodes[id].split = in[static_cast<std::size_t>(index[mid])][axis];
    const std::uint32_t l = Build(in, begin, mid);
    const std::uint32_t r = Build(in, mid, end);
    nodes[id].left = l;
    nodes[id].right = r;
    return id;
  }
};

KdTree::KdTree(const std::vector<Eigen::Vector3f>& points) : impl_(std::make_unique<Impl>()) {
  impl_->index.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) impl_->index[i] = static_cast<int>(i);
  if (!points.empty()) {
    impl_->nodes.reserve(points.size() / 4 + 1);
    impl_->Build(points, 0, static_cast<std::uint32_t>(points.size()));
  }
  impl_->points.resize(points.size());  // stored in tree order, so that leaves are contiguous
  for (std::size_t i = 0; i < points.size(); ++i) impl_->points[i] = points[static_cast<std::size_t>(impl_->index[i])];
}
KdTree::~KdTree() = default;

std::size_t KdTree::size() const { return impl_->points.size(); }

int KdTree::Nearest(const Eigen::Vector3f& q, float& squared_distance) const {
  const auto& nodes = impl_->nodes;
  if (nodes.empty()) return -1;
  float best = std::numeric_limits<float>::infinity();
  std::uint32_t best_i = 0;
  struct Item {
    std::uint32_t node;
    float d2;  // squared distance from q to the splitting plane that separates it
  };
  Item stack[64];
  int top = 0;
  stack[top++] = {0, 0.0f};
  while (top > 0) {
    const Item it = stack[--top];
    if (it.d2 >= best) continue;
    std::uint32_t n = it.node;
    while (nodes[n].axis >= 0) {
      const auto& node = nodes[n];
      const float diff = q[node.axis] - node.split;
      const std::uint32_t near = diff < 0 ? node.left : node.right, far = diff < 0 ? node.right : node.left;
      const float d2 = std::max(it.d2, diff * diff);
      if (d2 < best && top < 64) stack[top++] = {far, d2};
      n = near;
    }
    for (std::uint32_t i = nodes[n].begin; i < nodes[n].end; ++i) {
      const float d = (impl_->points[i] - q).squaredNorm();
      if (d < best) {
        best = d;
        best_i = i;
      }
    }
  }
  squared_distance = best;
  return impl_->index[best_i];
}

namespace {

// Spreads the low 10 bits of v to every third bit (Morton / Z-order interleaving).
std::uint32_t Spread(std::uint32_t v) {
  v &= 0x3FF;
  v = (v | (v << 16)) & 0x030000FF;
  v = (v | (v << 8)) & 0x0300F00F;
  v = (v | (v << 4)) & 0x030C30C3;
  v = (v | (v << 2)) & 0x09249249;
  return v;
}

// Query order along a Z curve over the queries' bounding box: neighbouring queries then walk
// the same tree nodes, which stay in cache (about twice as fast as file order on random input).
std::vector<std::uint32_t> SpatialOrder(const std::vector<Eigen::Vector3f>& q) {
  std::vector<std::uint32_t> order(q.size());
  if (q.empty()) return order;
  Eigen::Vector3f lo = q[0], hi = q[0];
  for (const auto& p : q) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3f scale = (1023.0f / (hi - lo).cwiseMax(Eigen::Vector3f::Constant(1e-9f)).array()).matrix();
  std::vector<std::uint64_t> keyed(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Eigen::Vector3f c = (q[i] - lo).cwiseProduct(scale);
    const std::uint64_t code = Spread(static_cast<std::uint32_t>(c.x())) | (Spread(static_cast<std::uint32_t>(c.y())) << 1) |
                               (Spread(static_cast<std::uint32_t>(c.z())) << 2);
    keyed[i] = (code << 32) | i;
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t i = 0; i < q.size(); ++i) order[i] = static_cast<std::uint32_t>(keyed[i] & 0xFFFFFFFFu);
  return order;
}

}  // namespace

std::vector<float> NearestDistances(const std::vector<Eigen::Vector3f>& queries,
                                    const std::vector<Eigen::Vector3f>& target, int threads) {
  std::vector<float> out(queries.size(), std::numeric_limits<float>::infinity());
  if (target.empty()) return out;
  const KdTree tree(target);
  const auto order = SpatialOrder(queries);
  ParallelFor(queries.size(), threads, [&](std::size_t a, std::size_t b, int) {
    float d2 = 0;
    for (std::size_t k = a; k < b; ++k) {
      const std::uint32_t i = order[k];
      if (tree.Nearest(queries[i], d2) >= 0) out[i] = std::sqrt(d2);
    }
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
