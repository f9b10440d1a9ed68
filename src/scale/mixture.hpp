// Internal to src/scale: the mixture over u = log s that the estimator searches (observations
// from the segments, components from the enabled priors), and the per-class combination that
// refines its best mode.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "metricsfm/scale.hpp"

namespace metricsfm::scale_internal {

struct Observation {
  int segment = -1;
  double height = 0;      // model units
  double log_h = 0;
  double weight = 1;
  double meas = 0;        // relative measurement sd
  double length = 0, width = 0;  // extent of the surface (model units), 0 = unknown
  // Extent of the co-planar run it belongs to (fragments of one worktop broken by a sink and a
  // hob): what the smallest-size gate reads, so that no fragment is too small to be its surface.
  double run_length = 0, run_width = 0;
  double points = 1;             // number of points
  double side_cover = -1;        // PlaneSegment::side_cover, -1 = unknown or not read
};

struct Component {          // one Gaussian in log height: a class, or one mark of a class
  int cls = 0;              // index into the enabled classes
  double mean = 0, sd = 0;  // metres
  double log_mean = 0, rel_sd = 0;
  double pi = 0;            // mixture weight
  double min_length = 0, min_width = 0;  // metres
  double max_length = 0, max_width = 0;  // metres, 0 = any
  bool tail = false;        // the wide part of a heavy-tailed class
  bool open_below = false;  // FurniturePrior::open_below
};

// Doors are matched only against door priors: their log heights and the door components
// are shifted far away, so one mixture holds both kinds and they never mix.
constexpr double kDoorShift = 100.0;

struct ClassComponents {
  std::vector<FurniturePrior> classes;     // the enabled classes (Component::cls indexes them)
  std::vector<Component> horizontal, doors;  // their mixture components by surface
};

// The enabled classes and their mixture components: one per class, or one per mark. Throws
// kScaleUndetermined when no class is enabled.
ClassComponents EnabledComponents(const PriorTable& priors);

struct Candidates {
  std::vector<Observation> obs;  // horizontal ones in segment order, then doors
  std::vector<bool> is_door;
  std::size_t tilted = 0;        // horizontal segments left out for their tilt (max_surface_tilt_deg)
  std::size_t boxed = 0;         // candidates closed by sides as boxes are: no table top or seat
};

// What the candidates left out, for a refusal or a warning: "N horizontal surfaces tilted ...
// were not read as furniture (...)", "N tops closed by sides ... (...)", joined by "; "; "" if none.
std::string LeftOutNote(const Candidates& cand, const ScaleOptions& opt);

// Candidate observations: horizontal surfaces above the floor (not the undersides of slabs), and
// floor-standing doors when `want_doors`. Throws kScaleUndetermined when no horizontal one is found.
Candidates FindCandidates(const std::vector<PlaneSegment>& segments, const ScaleContext& ctx, const ScaleOptions& opt,
                          bool want_doors);

class Mixture {
 public:
  Mixture(std::vector<Observation> obs, std::vector<Component> comps, double background_weight);

  const std::vector<Observation>& obs() const { return obs_; }
  const std::vector<Component>& comps() const { return comps_; }

  // Sum over observations of w log(bg + sum_j pi_j N(u + log h; m_j, s_ij)).
  double LogLikelihood(double u) const;
  double BackgroundLogLikelihood() const;
  // The component that explains observation i best at u, or -1 for the background.
  int Assign(std::size_t i, double u) const;

 private:
  double Sd(const Observation& o, const Component& c) const;

  std::vector<Observation> obs_;
  std::vector<Component> comps_;
  double log_bg_;
};

// One mixture over both kinds: horizontal observations first, then the doors shifted by
// kDoorShift (only when door priors are enabled).
Mixture BuildMixture(const Candidates& cand, const ClassComponents& cc, double background_weight);

struct Refined {
  double u = 0, rel_sigma = 0;
  std::vector<int> assignment;        // per observation: component or -1
  std::vector<double> obs_weight;     // share in the estimate
  int assigned = 0;
};

// Per-class combination at a fixed assignment, iterated until the assignment settles.
Refined RefineMode(const Mixture& mix, double u0, double rho);

// "3 chair_seat, 2 table_top" for an assignment, or "nothing".
std::string Explain(const Mixture& mix, const std::vector<FurniturePrior>& classes, const std::vector<int>& assignment);
// What the assignment says the surfaces are at `scale` (metres per model unit): "the surfaces at
// 0.45-0.47 m are chair_seat (3), those at 0.74 m table_top (2)", or "nothing fits".
std::string Meaning(const Mixture& mix, const std::vector<FurniturePrior>& classes, const std::vector<int>& assignment,
                    double scale);

}  // namespace metricsfm::scale_internal
