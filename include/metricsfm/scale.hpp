// Metric scale from furniture heights: the priors table and the estimator.
//
// The estimator works on the segments of an aligned cloud (z up, floor at z = 0, model units)
// and finds the scale s (metres per model unit) under which the horizontal surfaces are the
// heights furniture is: a likelihood over u = log s of a mixture of class priors plus a
// background class for distractors. Several classes must agree at one s, so a wrong mode (chair
// seats read as table tops) explains fewer segments than the right one: the ratios between
// classes decide between modes. The chosen mode is then re-estimated by combining per-class
// means (inverse variance, with a within-room correlation per class), which also gives sigma.
//
// The whole stage, estimate + Ceres refinement + writing WS/metric/, is ScaleAndApply in
// metricsfm/refine.hpp.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "metricsfm/options.hpp"
#include "metricsfm/segment.hpp"

namespace metricsfm {

// ---------------------------------------------------------------- priors

enum class PriorSurface { kHorizontal, kVerticalTop, kPoint };

struct FurniturePrior {
  std::string name;                 // "chair_seat", "table_top", ...
  std::string description;
  PriorSurface surface = PriorSurface::kHorizontal;
  double mean = 0;                  // metres (after region selection)
  double sd = 0;                    // metres, spread of one object
  double lo = 0, hi = 0;            // typical range (metres), informative
  std::vector<double> marks;        // discrete sizes (EN 1729); empty = one Gaussian
  double mark_sd = 0;               // spread of one mark (metres)
  double min_length = 0, min_width = 0;  // smallest plausible surface (metres), 0 = any
  double max_length = 0, max_width = 0;  // largest plausible surface (metres), 0 = any
  // "below": "open": the surface stands on legs (a table, a chair), so a top whose outline is
  // closed by sides down toward the floor (PlaneSegment::side_cover) is unlikely to be it.
  bool open_below = false;
  double weight = 1;                // relative mixture weight
  // Heavy tail: real pieces stray from any standard (a low desk, a high stool), so each class is
  // a core Gaussian plus a share `tail_weight` of one `tail_sd_factor` times wider: a piece far
  // from its class's mean weakens a reading instead of overturning it. 0 = a plain Gaussian.
  double tail_weight = 0;
  double tail_sd_factor = 3;
  bool enabled = true;              // used by the estimator
  std::string source;
};

struct PriorTable {
  std::string region;               // the region that was selected
  double background_weight = 0.4;   // mixture weight of the background class
  std::vector<FurniturePrior> classes;
  std::filesystem::path file;       // where it came from ("" = bundled)

  const FurniturePrior* Find(const std::string& name) const;
};

// Parses a priors table (datasets/furniture_priors.json format, docs/scale.md) and selects
// `region` ("" = the table's default_region): a class's region entry replaces its mean/sd.
// `enable` names classes to use besides those marked "default": true. Every problem (bad JSON,
// a missing key, sd <= 0, an unknown region or class) throws kBadInput naming `source`.
PriorTable ParsePriors(const std::string& json_text, const std::string& source, const std::string& region,
                       const std::vector<std::string>& enable = {});
PriorTable LoadPriors(const std::filesystem::path& file, const std::string& region,
                      const std::vector<std::string>& enable = {});
// The table shipped in datasets/furniture_priors.json (compiled in).
PriorTable BundledPriors(const std::string& region = "", const std::vector<std::string>& enable = {});
const std::string& BundledPriorsJson();

// ---------------------------------------------------------------- estimator

struct ScaleContext {
  bool floor_found = true;          // Alignment::floor_found
  double floor_share = 0;           // Alignment::floor_share
  double ceiling_height = 0;        // model units above the floor; 0 = unknown
  std::vector<double> camera_heights;  // model units above the floor (images), may be empty
};

struct ScaleOptions {
  double class_correlation = 0.5;   // correlation of heights of one class within a room (0..1)
  double min_mode_posterior = 0.6;  // refuse when the best mode holds less posterior than this ...
  bool accept_best = false;         // ... unless set: the best reading, with status "ambiguous"
  int min_assigned = 2;             // refuse when fewer segments fit a furniture class
  // A reading whose fitting classes' mean heights span less than this ratio is one kind of
  // height (seats only, tops only): nothing checks its class but the room, so its sigma is at
  // least the class's own relative spread, and it carries a warning.
  double min_height_ratio = 1.15;
  // Refuse (or, with accept_best, call "ambiguous") a reading whose relative sigma exceeds this:
  // a 95 % interval wider than +/- 9.8 % is no measurement.
  double max_rel_sigma = 0.05;
  double min_weight_points = 60;    // a segment with fewer points counts partially
  std::size_t min_points = 12;      // segments with fewer points are ignored
  // Furniture tops and seats are level: a horizontal segment whose plane tilts further than this
  // from level (the gravity is known to a fraction of a degree) is a fit across surfaces at
  // different heights (books on a shelf, a cushion and an armrest) or a sloped one, and is no
  // height evidence (`--max-surface-tilt`; 0 = every horizontal segment).
  double max_surface_tilt_deg = 5.0;
  // Read a top's sides (PlaneSegment::side_cover): a box is no table top or chair seat
  // (`--no-side-cover` to ignore them).
  bool use_side_cover = true;
  bool require_floor = true;        // refuse when the alignment found no floor, unless ...
  // ... it was seen in parts (at least this share of the cloud on its level) and the cameras, at
  // the estimated scale, stand where hand-held cameras are held above a floor (median height).
  double min_partial_floor_share = 0.005;
  double min_camera_height_m = 1.0, max_camera_height_m = 2.0;
  bool use_room_priors = true;      // weak ceiling / camera height priors to rank modes
  double grid_step = 0.0005;        // in log s

  void Check() const;         // kUsage naming the option
  OptionList ToList() const;
};

struct ScaleEvidence {
  int segment = -1;                 // PlaneSegment::id
  std::string cls;                  // class name, or "background"
  double height_model = 0;          // measured height above the floor, model units
  double height_m = 0;              // the same at the estimated scale
  double prior_mean_m = 0;          // the assigned prior (mark) mean, 0 for background
  double prior_sigma_m = 0;
  double weight = 0;                // share of this segment in the estimate (sums to 1), 0 = unused
};

// A weak room cue (the ceiling's height, the cameras' median height above the floor): never a
// reading of its own, it only ranks the readings the furniture leaves open. `contribution` is
// what it added, in nats of log posterior, to the chosen reading over the runner-up (0 with one).
struct ScaleCue {
  std::string name;                 // "ceiling_height" or "camera_height"
  double value_model = 0;           // model units above the floor
  double value_m = 0;               // the same at the estimated scale
  double prior_median_m = 0;        // log-normal prior: median and sd of log
  double prior_log_sd = 0;
  double contribution = 0;
};

struct ScaleMode {
  double scale = 0;
  double posterior = 0;             // share of the posterior mass (modes sum to 1)
  int assigned = 0;                 // segments that fit a class at this scale
  std::string explanation;          // e.g. "3 chair_seat, 2 table_top"
  std::string meaning;              // e.g. "the surfaces at 0.45-0.47 m are chair_seat (3), those at 0.74 m table_top (2)"
};

struct ScaleEstimate {
  // "ok", or "ambiguous": the best of several readings, kept because ScaleOptions::accept_best
  // was set although it holds less than min_mode_posterior (modes[0].posterior says how much).
  std::string status = "ok";
  double scale = 0;                 // metres per model unit
  double rel_sigma = 0;             // sigma of s / s (= sigma of log s)
  double lo95 = 0, hi95 = 0;        // 95 % interval of s
  std::vector<ScaleEvidence> evidence;   // every candidate segment, assigned or not
  std::vector<ScaleMode> modes;          // best first; modes[0] is the estimate's
  std::vector<ScaleCue> cues;            // the room cues that were used
  std::string region;
  std::vector<std::string> warnings;     // e.g. the floor was seen only in parts
};

// The furniture scale of `segments` (heights in model units). Throws kScaleUndetermined with a
// message naming what is missing (no floor, no horizontal surfaces, nothing fits a prior, only
// one segment fits, or several scales explain the heights equally well).
ScaleEstimate EstimateScale(const std::vector<PlaneSegment>& segments, const ScaleContext& context,
                            const PriorTable& priors, const ScaleOptions& options = {});

// One class's contribution to the combined estimate: the log ratios prior/measured of its
// members. Exposed so that an oracle (true classes, true heights) combines exactly as the
// estimator does.
struct ClassGroup {
  double prior_mean = 0, prior_sd = 0;  // metres
  std::vector<double> heights;          // model units
  std::vector<double> weights;          // one per height (1 if empty): weights of the mean
  std::vector<double> meas_rel_sd;      // relative measurement sd per height (0 if empty)
};
struct CombinedScale {
  double scale = 0, rel_sigma = 0;
  std::vector<double> group_weight;     // share of each group (sums to 1)
  std::vector<double> group_scale;      // each group's own scale (0 for empty groups)
  double chi2 = 0;                      // sum over groups of (log scale_k - log scale)^2 / v_k
  int dof = 0;                          // groups used - 1
};
// u = sum_k ubar_k / v_k / sum_k 1 / v_k with v_k = r_k^2 (rho + (1 - rho) / n_k) + meas^2 / n_k,
// r_k = prior_sd / prior_mean, ubar_k the weighted mean log ratio, n_k its effective count
// (sum w)^2 / sum w^2. The estimator weighs a segment by sqrt(points): larger surfaces are
// measured better and are less often fragments. Empty groups are skipped; throws kScaleUndetermined if all are.
CombinedScale CombineClassGroups(const std::vector<ClassGroup>& groups, double class_correlation);

}  // namespace metricsfm
