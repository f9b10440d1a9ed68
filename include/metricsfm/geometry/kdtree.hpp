// An exact nearest-neighbour search over float points: a static 3-d tree of our own (PCL's FLANN
// wrapper costs more per single query than the search itself: vectors and an OpenMP region per
// call). Built once, then queried from any number of threads.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <vector>

namespace metricsfm::geometry {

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

}  // namespace metricsfm::geometry
