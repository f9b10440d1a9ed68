// Cloud-to-cloud nearest-neighbour distances by the k-d tree of metricsfm_geometry, queried on
// several threads, and their statistics.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "metricsfm/eval.hpp"
#include "metricsfm/geometry/kdtree.hpp"
#include "metricsfm/threads.hpp"

namespace metricsfm {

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
  const geometry::KdTree tree(target);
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
