// Procedural surface textures. Each is a function of the position on the surface in metres,
// chosen so that SIFT finds features where a real room has them (floors, posters, wood, books)
// and few on painted walls and ceilings.
#pragma once

#include <Eigen/Core>

#include "metricsfm/synth.hpp"

namespace metricsfm::synth {

// Linear RGB albedo in [0, 1] at surface coordinates (u, v), metres.
Eigen::Vector3d Albedo(const Material& m, double u, double v);

}  // namespace metricsfm::synth
