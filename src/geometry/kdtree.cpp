#include "metricsfm/geometry/kdtree.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>

namespace metricsfm::geometry {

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

}  // namespace metricsfm::geometry
