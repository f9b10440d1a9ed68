// Ray casting into a generated scene with the generator's own tracer, for tests that need the
// exact depth or visibility of a surface. The tracer is private to src/synth; this wrapper keeps
// its header inside the support library.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "metricsfm/synth.hpp"

namespace metricsfm::test {

struct RayHit {
  double t = 0;  // along the ray: origin + t * dir
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

class SceneRays {
 public:
  explicit SceneRays(const SynthScene& scene);  // `scene` must outlive this
  ~SceneRays();
  // The nearest surface along origin + t * dir (dir need not be unit length).
  bool Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, RayHit& hit) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metricsfm::test
