// The furniture-height scale estimator: a mixture likelihood over u = log s, searched on a
// grid (modes, their posterior shares), then the best mode refined by per-class combination.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "metricsfm/error.hpp"
#include "metricsfm/scale.hpp"
#include "mixture.hpp"
#include "room_cues.hpp"

namespace metricsfm {
namespace {

using scale_internal::Candidates;
using scale_internal::ClassComponents;
using scale_internal::Component;
using scale_internal::Mixture;
using scale_internal::Observation;
using scale_internal::Refined;
using scale_internal::FindImplausibleCue;
using scale_internal::ImplausibleCue;
using scale_internal::kCeilingCue;
using scale_internal::RoomCues;
using scale_internal::RoomLogPrior;

constexpr double kZ95 = 1.959963984540054;  // two-sided 95 % quantile of the normal

std::string Fmt(double v, int prec = 3) {
  std::ostringstream o;
  o.precision(prec);
  o << v;
  return o.str();
}

std::string PartialFloorSeen(const ScaleContext& ctx) {
  return "the floor was seen only in parts (" + Fmt(100 * ctx.floor_share, 2) + " % of the cloud)";
}

std::string CameraWindow(const ScaleOptions& opt) {
  return Fmt(opt.min_camera_height_m) + "-" + Fmt(opt.max_camera_height_m) + " m";
}

// Whether a floor seen only in parts is used: a plain floor under a camera looking at desks
// reconstructs sparsely, so it counts when the cameras confirm it below (checked once the
// scale is known). Throws when there is no floor to measure heights from.
bool UsesPartialFloor(const ScaleContext& ctx, const ScaleOptions& opt) {
  const bool partial_floor = opt.require_floor && !ctx.floor_found && ctx.floor_share >= opt.min_partial_floor_share &&
                             ctx.camera_heights.size() >= 3;
  if (opt.require_floor && !ctx.floor_found && !partial_floor)
    throw Error(ErrorKind::kScaleUndetermined,
                "scale undetermined: no floor was found, so no heights above the floor can be measured");
  return partial_floor;
}

// Median height of the cameras (model units), 0 with fewer than 3 known.
double MedianCameraHeight(const ScaleContext& ctx) {
  std::vector<double> heights_cam = ctx.camera_heights;
  heights_cam.erase(std::remove_if(heights_cam.begin(), heights_cam.end(), [](double h) { return !(h > 0); }),
                    heights_cam.end());
  if (heights_cam.size() < 3) return 0;
  std::nth_element(heights_cam.begin(), heights_cam.begin() + heights_cam.size() / 2, heights_cam.end());
  return heights_cam[heights_cam.size() / 2];
}

struct Grid {
  double umin = 0, step = 0;
  std::size_t n = 0;
  double U(std::size_t i) const { return umin + step * static_cast<double>(i); }
};

// Grid over u covering every candidate alignment of an observation with a prior of its kind;
// with a partial floor, only scales that put the cameras where hand-held cameras are held.
Grid SearchGrid(const Mixture& mix, const ScaleContext& ctx, const ScaleOptions& opt, bool partial_floor,
                double median_camera) {
  double umin = std::numeric_limits<double>::max(), umax = -umin;
  for (const auto& o : mix.obs())
    for (const auto& c : mix.comps()) {
      const double d = c.log_mean - o.log_h;
      if (std::abs(d) > scale_internal::kDoorShift / 2) continue;
      umin = std::min(umin, d);
      umax = std::max(umax, d);
    }
  umin -= 0.3;
  umax += 0.3;
  if (partial_floor) {
    const double lo = median_camera > 0 ? std::log(opt.min_camera_height_m / median_camera) : umax;
    const double hi = median_camera > 0 ? std::log(opt.max_camera_height_m / median_camera) : umin;
    umin = std::max(umin, lo);
    umax = std::min(umax, hi);
    if (!(umax > umin))
      throw Error(ErrorKind::kScaleUndetermined, "scale undetermined: " + PartialFloorSeen(ctx) +
                                                     " and no furniture scale puts the cameras " + CameraWindow(opt) +
                                                     " above it");
  }
  Grid g;
  g.umin = umin;
  g.step = std::max(opt.grid_step, (umax - umin) / 200000.0);
  g.n = static_cast<std::size_t>(std::ceil((umax - umin) / g.step)) + 1;
  return g;
}

struct Profile {
  std::vector<double> lp;    // log posterior (up to a constant) at each grid point
  std::vector<double> room;  // its room-prior part
  double base = 0;           // log likelihood with every segment background
};

Profile LogPosterior(const Mixture& mix, const Grid& grid, const ScaleContext& ctx, const ScaleOptions& opt,
                     double median_camera) {
  Profile p;
  p.base = mix.BackgroundLogLikelihood();
  p.lp.resize(grid.n);
  p.room.resize(grid.n);
  for (std::size_t i = 0; i < grid.n; ++i) {
    const double u = grid.U(i);
    p.room[i] = opt.use_room_priors ? RoomLogPrior(u, ctx, median_camera) : 0.0;
    p.lp[i] = mix.LogLikelihood(u) + p.room[i];
  }
  return p;
}

// Local maxima that furniture explains, merged unless separated by a valley of at least 1 nat.
std::vector<std::size_t> FindPeaks(const Profile& p) {
  const std::vector<double>& lp = p.lp;
  std::vector<std::size_t> peaks;
  for (std::size_t i = 1; i + 1 < lp.size(); ++i)
    if (lp[i] > lp[i - 1] && lp[i] >= lp[i + 1] && lp[i] - p.room[i] - p.base > 1.0) peaks.push_back(i);
  bool merged = true;
  while (merged && peaks.size() > 1) {
    merged = false;
    for (std::size_t k = 0; k + 1 < peaks.size(); ++k) {
      const std::size_t a = peaks[k], b = peaks[k + 1];
      const double valley = *std::min_element(lp.begin() + a, lp.begin() + b + 1);
      if (valley > std::min(lp[a], lp[b]) - 1.0) {
        peaks.erase(peaks.begin() + (lp[a] >= lp[b] ? k + 1 : k));
        merged = true;
        break;
      }
    }
  }
  return peaks;
}

[[noreturn]] void ThrowNoFit(const std::vector<Observation>& obs, const ScaleContext& ctx, const ScaleOptions& opt,
                             bool partial_floor) {
  std::string hs;
  int shown = 0;
  for (const auto& o : obs)
    if (shown++ < 8) hs += (hs.empty() ? "" : ", ") + Fmt(o.height);
  throw Error(ErrorKind::kScaleUndetermined,
              "scale undetermined: " +
                  (partial_floor ? PartialFloorSeen(ctx) + " and, at the scales that put the cameras " + CameraWindow(opt) +
                                       " above it, "
                                 : std::string()) +
                  "no two segment heights fit the furniture priors at one scale (" + std::to_string(obs.size()) +
                  " horizontal segments at heights " + hs + " model units)");
}

// Posterior share of each mode (unnormalised): furniture-explained mass in its basin.
std::vector<double> ModeMasses(const Profile& p, const std::vector<std::size_t>& peaks) {
  const std::vector<double>& lp = p.lp;
  const double top = *std::max_element(lp.begin(), lp.end());
  std::vector<double> mass(peaks.size(), 0.0);
  for (std::size_t k = 0; k < peaks.size(); ++k) {
    std::size_t lo = 0, hi = lp.size() - 1;
    if (k > 0) lo = std::min_element(lp.begin() + peaks[k - 1], lp.begin() + peaks[k] + 1) - lp.begin();
    if (k + 1 < peaks.size()) hi = std::min_element(lp.begin() + peaks[k], lp.begin() + peaks[k + 1] + 1) - lp.begin();
    for (std::size_t i = lo; i <= hi; ++i) mass[k] += std::max(0.0, std::exp(lp[i] - top) - std::exp(p.base + p.room[i] - top));
  }
  return mass;
}

// Up to 6 modes by posterior share into `modes`, best first; returns the best one refined.
Refined RankModes(const Mixture& mix, const std::vector<FurniturePrior>& classes, const Grid& grid,
                  const std::vector<std::size_t>& peaks, const std::vector<double>& mass, const ScaleOptions& opt,
                  std::vector<ScaleMode>& modes) {
  double total = 0;
  for (double m : mass) total += m;
  std::vector<std::size_t> order(peaks.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return mass[a] > mass[b]; });
  Refined best;
  for (std::size_t rank = 0; rank < order.size() && rank < 6; ++rank) {
    const std::size_t k = order[rank];
    const double share = total > 0 ? mass[k] / total : 0;
    if (rank > 0 && share < 0.005) break;
    const double u0 = grid.U(peaks[k]);
    const Refined r = scale_internal::RefineMode(mix, u0, opt.class_correlation);
    if (rank == 0) best = r;
    ScaleMode m;
    m.scale = std::exp(rank == 0 ? r.u : u0);
    m.posterior = share;
    m.assigned = r.assigned;
    m.explanation = scale_internal::Explain(mix, classes, r.assignment);
    m.meaning = scale_internal::Meaning(mix, classes, r.assignment, m.scale);
    modes.push_back(m);
  }
  return best;
}

// What each reading would mean, best first: "0.9871 (p 0.55: the surfaces at 0.45-0.47 m are
// chair_seat (3), those at 0.74 m table_top (2))".
std::string Readings(const std::vector<ScaleMode>& modes) {
  std::string alts;
  for (std::size_t i = 0; i < modes.size() && i < 3; ++i)
    alts += (alts.empty() ? "" : "; ") + Fmt(modes[i].scale, 4) + " (p " + Fmt(modes[i].posterior, 2) + ": " +
            modes[i].meaning + ")";
  return alts;
}

// What evidence would decide between the two best readings: the room's own height and the
// cameras' under each (or that they were not seen), and furniture of another kind of height.
std::string WhatWouldDecide(const std::vector<ScaleMode>& modes, const ScaleContext& ctx, double median_camera) {
  std::string s = "a piece of another kind of height (a seat beside table tops, a counter beside a table)";
  auto under_each = [&](const char* what, double value) {
    return std::string(", or ") + what + " (" + Fmt(value * modes[0].scale) + " m under the first reading, " +
           Fmt(value * modes[1].scale) + " m under the second)";
  };
  if (modes.size() < 2) return s + " would decide";
  s += ctx.ceiling_height > 0 ? under_each("the ceiling's height, if it is unusual", ctx.ceiling_height)
                              : ", or the ceiling, not seen here,";
  if (median_camera > 0) s += under_each("the cameras' height", median_camera);
  return s + " would decide";
}

// Ratio of the highest to the lowest prior mean among the classes the reading assigns (core
// fits only), and the largest relative spread among them: a ratio of 1 means every fitting
// segment is one kind of furniture height.
struct KindsOfHeight {
  double ratio = 1, max_rel_sd = 0;
};
KindsOfHeight Kinds(const Mixture& mix, const Refined& best) {
  double lo = 0, hi = 0;
  KindsOfHeight k;
  for (int a : best.assignment) {
    if (a < 0 || mix.comps()[a].tail) continue;  // doors count: their mean is in metres too
    const Component& c = mix.comps()[a];
    lo = lo > 0 ? std::min(lo, c.mean) : c.mean;
    hi = std::max(hi, c.mean);
    k.max_rel_sd = std::max(k.max_rel_sd, c.rel_sd);
  }
  if (lo > 0) k.ratio = hi / lo;
  return k;
}

// A reading the evidence does not decide: refused with "scale undetermined: <refusal>", or, with
// accept_best, kept with status "ambiguous" and the warning "ambiguous: <kept>".
// A room cue further than this many sd from its median: no room of the kind has it.
constexpr double kImplausibleRoomZ = 3.0;

void RefuseOrKeepAmbiguous(ScaleEstimate& est, const ScaleOptions& opt, const std::string& refusal,
                           const std::string& kept) {
  if (!opt.accept_best)
    throw Error(ErrorKind::kScaleUndetermined,
                "scale undetermined: " + refusal + " (or --accept-best writes the best reading as ambiguous)");
  est.status = "ambiguous";
  est.warnings.push_back("ambiguous: " + kept + "; written because the best reading was asked for");
}

// One kind of height (seats only, table tops only) has no ratio between kinds to check it: the
// room's height and the cameras' chose its class, and all its pieces may be one unusual model
// (lounge chairs read as sofas), so the interval is that class's own spread, not its spread over
// the square root of the pieces; a warning says so. When the room disagrees with the reading (its
// ceiling or its cameras more than 3 sd from where rooms have them: a ceiling outside 2.0-3.6 m,
// cameras outside 1.1-1.9 m), nothing supports the class: refused or ambiguous. A camera-less scan
// aligned on its side reads a wall as the floor and a cabinet's side faces as worktops: the
// "ceiling" is then the far wall, 6.6 m up.
void OneKindOfHeight(const Mixture& mix, const Refined& best, const ScaleContext& ctx, double median_camera,
                     const ScaleOptions& opt, ScaleEstimate& est) {
  const KindsOfHeight k = Kinds(mix, best);
  if (k.ratio >= opt.min_height_ratio) return;
  est.rel_sigma = std::max(est.rel_sigma, k.max_rel_sd);
  est.warnings.push_back("one kind of furniture height only (" + est.modes[0].explanation +
                         "): the room's height and the cameras chose its class, and the interval is the class's own "
                         "spread (" + Fmt(100 * k.max_rel_sd, 2) + " %); a second kind of furniture would narrow it");
  if (!opt.use_room_priors) return;
  const ImplausibleCue bad = FindImplausibleCue(best.u, ctx, median_camera, kImplausibleRoomZ);
  if (!bad.cue) return;
  const std::string what = "one kind of furniture height only (" + est.modes[0].meaning + "), and at its scale the " +
                           (bad.cue == &kCeilingCue ? std::string("ceiling stands ") : std::string("cameras stand ")) +
                           Fmt(bad.value_m) + " m above the floor, where no room has them";
  RefuseOrKeepAmbiguous(est, opt, what + " (was the floor found, or a wall taken for it?)", what);
}

// Whatever kinds of furniture agree on it, a reading at which the room itself stands where rooms do
// not (its ceiling or its cameras more than kImplausibleRoomZ sd from where rooms have them) is not
// called ok: a living room's low lounge seats (0.34-0.38 m) and one small shelf top read as standard
// seats and a worktop agree with each other at 1.24 times the truth, and put the ceiling at 4.1 m.
// The cues still choose nothing: the reading is refused, or written as ambiguous.
void CheckRoomPlausible(const Refined& best, const ScaleContext& ctx, double median_camera, const ScaleOptions& opt,
                        ScaleEstimate& est) {
  if (!opt.use_room_priors) return;
  const ImplausibleCue bad = FindImplausibleCue(best.u, ctx, median_camera, kImplausibleRoomZ);
  if (!bad.cue) return;
  const std::string what = "the best reading (" + est.modes[0].meaning + ") puts the " +
                           (bad.cue == &kCeilingCue ? std::string("ceiling ") : std::string("cameras ")) + Fmt(bad.value_m) +
                           " m above the floor, where rooms do not have " +
                           (bad.cue == &kCeilingCue ? "it (2.0-3.6 m)" : "them (1.1-1.9 m)");
  RefuseOrKeepAmbiguous(est, opt, what + "; is the furniture of a standard kind?", what);
}

// An interval wider than +/- 1.96 max_rel_sigma is no measurement: seats alone (5.4 % spread) or
// a sofa alone cannot tell a lounge chair from a standard seat, and classes that disagree widen
// sigma past it.
void CheckPrecise(ScaleEstimate& est, const ScaleOptions& opt) {
  if (est.rel_sigma <= opt.max_rel_sigma) return;
  const std::string what = "the best reading (" + est.modes[0].explanation + ") fixes the scale only to +/- " +
                           Fmt(100 * kZ95 * est.rel_sigma, 2) + " % (95 %), wider than +/- " +
                           Fmt(100 * kZ95 * opt.max_rel_sigma, 2) + " %";
  RefuseOrKeepAmbiguous(est, opt, what + "; a second kind of furniture (seats and table tops, a counter) would decide",
                        what);
}

// Undetermined: too little evidence (always refused), or several scales explain the heights about
// equally.
void CheckDecided(const Refined& best, const ScaleContext& ctx, double median_camera, const ScaleOptions& opt,
                  ScaleEstimate& est) {
  const std::vector<ScaleMode>& modes = est.modes;
  if (best.assigned < opt.min_assigned) {
    // What the pieces found could be, each reading with the scale it would give: one table top
    // alone could as well be a worktop or a bed.
    const std::string readings = best.assigned > 0 && !modes.empty()
                                     ? "; what they could be: " + Readings(modes) +
                                           "; another piece of furniture would decide"
                                     : "";
    throw Error(ErrorKind::kScaleUndetermined,
                "scale undetermined: only " + std::to_string(best.assigned) + " segment" +
                    (best.assigned == 1 ? "" : "s") + " fit a furniture class (" + modes[0].explanation +
                    "); at least " + std::to_string(opt.min_assigned) + " are needed" + readings);
  }
  if (modes[0].posterior >= opt.min_mode_posterior) return;
  RefuseOrKeepAmbiguous(est, opt,
                        "the heights fit several scales about equally (" + Readings(modes) + "); " +
                            WhatWouldDecide(modes, ctx, median_camera),
                        "the best reading holds only " + Fmt(modes[0].posterior, 2) + " of the posterior (" +
                            Readings(modes) + ")");
}

// A partial floor counts only when the cameras at the estimated scale stand where hand-held
// cameras are held (the refined mode can drift just outside the window the search was limited
// to); returns the warning that says so.
std::string CheckCamerasAboveFloor(const ScaleContext& ctx, const ScaleOptions& opt, double median_camera, double scale,
                                   const std::string& explanation) {
  const double cam_m = median_camera * scale;
  if (!(cam_m >= opt.min_camera_height_m && cam_m <= opt.max_camera_height_m))
    throw Error(ErrorKind::kScaleUndetermined,
                "scale undetermined: " + PartialFloorSeen(ctx) + " and the cameras at the best scale (" + explanation +
                    ") stand " + Fmt(cam_m) + " m above it, not where hand-held cameras are held (" + CameraWindow(opt) +
                    ")");
  return PartialFloorSeen(ctx) + "; taken as the floor because the cameras stand " + Fmt(cam_m) + " m above it";
}

// Every candidate segment with its class at the best mode (or background) and its weight.
std::vector<ScaleEvidence> Evidence(const Mixture& mix, const std::vector<FurniturePrior>& classes, const Refined& best,
                                    double scale) {
  std::vector<ScaleEvidence> out;
  for (std::size_t i = 0; i < mix.obs().size(); ++i) {
    const Observation& o = mix.obs()[i];
    ScaleEvidence e;
    e.segment = o.segment;
    e.height_model = o.height;
    e.height_m = o.height * scale;
    const int a = best.assignment[i];
    if (a >= 0) {
      const Component& c = mix.comps()[a];
      e.cls = classes[c.cls].name;
      e.prior_mean_m = c.mean;
      e.prior_sigma_m = c.sd;
      e.weight = best.obs_weight[i];
    } else {
      e.cls = "background";
    }
    out.push_back(e);
  }
  return out;
}

// The estimate from the candidates (EstimateScale, which adds what the candidates left out to a refusal).
ScaleEstimate EstimateFromCandidates(const Candidates& cand, const scale_internal::ClassComponents& cc,
                                     const ScaleContext& ctx, const PriorTable& priors, const ScaleOptions& opt,
                                     bool partial_floor) {
  const Mixture mix = scale_internal::BuildMixture(cand, cc, priors.background_weight);
  const double median_camera = MedianCameraHeight(ctx);
  const Grid grid = SearchGrid(mix, ctx, opt, partial_floor, median_camera);
  const Profile profile = LogPosterior(mix, grid, ctx, opt, median_camera);
  const std::vector<std::size_t> peaks = FindPeaks(profile);
  if (peaks.empty()) ThrowNoFit(cand.obs, ctx, opt, partial_floor);

  ScaleEstimate est;
  est.region = priors.region;
  const Refined best = RankModes(mix, cc.classes, grid, peaks, ModeMasses(profile, peaks), opt, est.modes);
  CheckDecided(best, ctx, median_camera, opt, est);
  est.scale = std::exp(best.u);
  if (partial_floor)
    est.warnings.push_back(CheckCamerasAboveFloor(ctx, opt, median_camera, est.scale, est.modes[0].explanation));
  est.rel_sigma = best.rel_sigma;
  OneKindOfHeight(mix, best, ctx, median_camera, opt, est);
  if (est.status != "ambiguous") CheckRoomPlausible(best, ctx, median_camera, opt, est);
  CheckPrecise(est, opt);
  est.lo95 = std::exp(best.u - kZ95 * est.rel_sigma);
  est.hi95 = std::exp(best.u + kZ95 * est.rel_sigma);
  est.evidence = Evidence(mix, cc.classes, best, est.scale);
  if (opt.use_room_priors) est.cues = RoomCues(ctx, median_camera, est.modes);
  return est;
}

}  // namespace

ScaleEstimate EstimateScale(const std::vector<PlaneSegment>& segments, const ScaleContext& ctx,
                            const PriorTable& priors, const ScaleOptions& opt) {
  const bool partial_floor = UsesPartialFloor(ctx, opt);
  const ClassComponents cc = scale_internal::EnabledComponents(priors);
  const Candidates cand = scale_internal::FindCandidates(segments, ctx, opt, !cc.doors.empty());
  // A refusal (or an ambiguous reading) says what was left out, so that a user can tell a bare
  // room from a tilted model or a room of cabinets.
  const std::string left_out = scale_internal::LeftOutNote(cand, opt);
  try {
    ScaleEstimate est = EstimateFromCandidates(cand, cc, ctx, priors, opt, partial_floor);
    if (est.status == "ambiguous" && !left_out.empty()) est.warnings.push_back(left_out);
    return est;
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kScaleUndetermined || left_out.empty()) throw;
    throw Error(e.kind(), e.what() + ("; " + left_out));
  }
}

}  // namespace metricsfm
