// Procedural surface textures. Each is a function of the position on the surface in metres,
// chosen so that SIFT finds features where a real room has them (floors, posters, wood, books)
// and few on painted walls and ceilings.
#pragma once

#include <Eigen/Core>

#include "metricsfm/synth.hpp"

namespace metricsfm::synth {

// Linear RGB albedo in [0, 1] at surface coordinates (u, v), metres.
Eigen::Vector3d Albedo(const Material& m, double u, double v);

// Shift of box `index`'s texture coordinates, so that equal parts do not look alike. Posters
// keep their own frame: their pattern is laid out from the corner.
inline double TextureOffset(const SynthScene& scene, int index) {
  const Box& b = scene.boxes[static_cast<std::size_t>(index)];
  return scene.materials[static_cast<std::size_t>(b.material)].kind == MaterialKind::kPoster ? 0.0 : 1.37 * index;
}

}  // namespace metricsfm::synth
