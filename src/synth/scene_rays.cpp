#include "metricsfm/synth.hpp"
#include "tracer.hpp"

namespace metricsfm {

struct SceneRays::Impl {
  explicit Impl(const SynthScene& scene) : tracer(scene) {}
  synth::Tracer tracer;
};

SceneRays::SceneRays(const SynthScene& scene) : impl_(std::make_unique<Impl>(scene)) {}
SceneRays::~SceneRays() = default;

bool SceneRays::Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, SceneRayHit& hit) const {
  synth::Hit h;
  if (!impl_->tracer.Trace(origin, dir, h)) return false;
  hit.t = h.t;
  hit.normal = h.normal;
  return true;
}

}  // namespace metricsfm
