// Ray casting against the room (the inside of a box) and its furniture (upright boxes and
// cylinders), with a bounding volume hierarchy over the furniture. Internal to src/synth.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "metricsfm/synth.hpp"

namespace metricsfm::synth {

struct Hit {
  double t = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  int material = -1;
  double u = 0, v = 0;  // surface coordinates in metres, for textures
};

class Tracer {
 public:
  explicit Tracer(const SynthScene& scene);
  // Nearest hit along origin + t * dir (dir need not be unit length); false if the ray
  // leaves the room (it cannot from inside).
  bool Trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, Hit& hit) const;
  // Whether `p` lies inside a furniture solid other than `skip`, grown by `eps`.
  bool InsideSolid(const Eigen::Vector3d& p, int skip, double eps) const;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int first = 0, count = 0;   // leaf range in order_
  };
  int Build(int first, int count);
  bool HitRoom(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& hit) const;
  bool HitBox(int index, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit& hit) const;

  const SynthScene& scene_;
  std::vector<Node> nodes_;
  std::vector<int> order_;
  std::vector<Eigen::Vector3d> box_lo_, box_hi_;  // world-aligned bounds of each box
  std::vector<double> box_cos_, box_sin_;         // of each box's yaw: a video's frames cast billions of rays
};

}  // namespace metricsfm::synth
