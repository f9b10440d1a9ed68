// Test helpers: synthetic rooms whose furniture heights follow our priors table, the ideal
// segment list of a room (every box top, as a perfect segmenter would see it), and the oracle
// (the estimator's own class combination applied to the true objects and true heights).
#pragma once

#include <random>
#include <string>
#include <vector>

#include "metricsfm/scale.hpp"
#include "metricsfm/synth.hpp"

namespace metricsfm::test {

// The prior class a synthetic furniture class is judged by ("" = a distractor).
std::string PriorClassOf(FurnitureClass c);

// Synth heights from the priors: each furniture class gets its prior class's mean and sd and
// range; exact = every class at its mean with no spread.
FurnitureHeights HeightsFromPriors(const PriorTable& priors, bool exact);

struct TruthSegments {
  std::vector<PlaneSegment> segments;   // heights in model units
  std::vector<std::string> truth;       // per segment: prior class, or "" for distractors
};
// Horizontal box tops of at least 0.2 m x 0.2 m (a segmenter's view), in model units
// (metres multiplied by `units_per_metre`), heights perturbed by
// `noise_m` (metres, Gaussian).
TruthSegments SegmentsFromScene(const SynthScene& scene, double units_per_metre, double noise_m, std::mt19937& rng);

// The oracle's scale (metres per model unit) for a scene expressed at `units_per_metre`: the
// true top heights of the objects whose class has an enabled prior, grouped by prior class.
double OracleScale(const SynthScene& scene, const PriorTable& priors, double units_per_metre, double rho);

}  // namespace metricsfm::test
