// Internal to src/eval: a k-d tree over float points, a small parallel-for, and helpers.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

namespace metricsfm {

int ThreadCount(int threads);
// body(begin, end, thread_index) over [0, n) split into contiguous chunks.
void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t, std::size_t, int)>& body);

class KdTree {
 public:
  explicit KdTree(const std::vector<Eigen::Vector3f>& points);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;
  // Index of the nearest point (-1 when the tree is empty); thread-safe.
  int Nearest(const Eigen::Vector3f& q, float& squared_distance) const;
  std::size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Diagonal of the box between the 2nd and 98th percentiles of each coordinate (robust size).
double RobustDiagonal(const std::vector<Eigen::Vector3f>& points);

}  // namespace metricsfm
