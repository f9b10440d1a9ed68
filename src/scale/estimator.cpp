// The furniture-height scale estimator: a mixture likelihood over u = log s, searched on a
// grid (modes, their posterior shares), then the best mode refined by per-class combination.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include "metricsfm/error.hpp"
#include "metricsfm/scale.hpp"

namespace metricsfm {
namespace {

// Background: uniform in log height over 5 cm - 5 m (shelves, clutter, windowsills, ...).
constexpr double kBackgroundLogSpan = 4.605170185988091;  // log(5 / 0.05)
// Weak room priors, used only to rank modes: ceilings 2.2-3.7 m, hand-held cameras 1-2 m.
constexpr double kCeilingLogMean = 0.993251773010283;     // log 2.7 m
constexpr double kCeilingLogSd = 0.18;
constexpr double kCameraLogMean = 0.371563556432483;      // log 1.45 m
constexpr double kCameraLogSd = 0.25;
constexpr double kGate = 3.0;  // a segment is assigned only within 3 sigma of a prior
// A segment smaller than 0.75 x a class's min_size at the candidate scale (occlusion allowed
// for) is unlikely to be that class: its density is multiplied by 0.02.
constexpr double kSizeSlack = 0.75;
// Occlusion only makes a surface smaller; it reads larger than its object only by a rim of edge
// points, so the largest plausible size gets a slack of its own.
constexpr double kMaxSizeSlack = 0.9;
const double kLogSmall = std::log(0.02);

struct Observation {
  int segment = -1;
  double height = 0;      // model units
  double log_h = 0;
  double weight = 1;
  double meas = 0;        // relative measurement sd
  double length = 0, width = 0;  // extent of the surface (model units), 0 = unknown
  double points = 1;             // number of points
};

struct Component {          // one Gaussian in log height: a class, or one mark of a class
  int cls = 0;              // index into the enabled classes
  double mean = 0, sd = 0;  // metres
  double log_mean = 0, rel_sd = 0;
  double pi = 0;            // mixture weight
  double min_length = 0, min_width = 0;  // metres
  double max_length = 0, max_width = 0;  // metres, 0 = any
};

// log of the size factor of observation o for component c at scale exp(u).
double SizeTerm(const Observation& o, const Component& c, double s) {
  if (o.length <= 0) return 0;
  if (o.length * s < kSizeSlack * c.min_length || o.width * s < kSizeSlack * c.min_width) return kLogSmall;
  if (c.max_length > 0 && (o.length * s > c.max_length / kMaxSizeSlack || o.width * s > c.max_width / kMaxSizeSlack))
    return kLogSmall;
  return 0;
}

double LogNormalPdf(double x, double m, double s) {
  const double z = (x - m) / s;
  return -0.5 * z * z - std::log(s * std::sqrt(2 * std::numbers::pi));
}

std::string Fmt(double v, int prec = 3) {
  std::ostringstream o;
  o.precision(prec);
  o << v;
  return o.str();
}

class Mixture {
 public:
  Mixture(std::vector<Observation> obs, std::vector<Component> comps, double background_weight)
      : obs_(std::move(obs)), comps_(std::move(comps)), log_bg_(std::log(background_weight / kBackgroundLogSpan)) {}

  const std::vector<Observation>& obs() const { return obs_; }
  const std::vector<Component>& comps() const { return comps_; }

  double Sd(const Observation& o, const Component& c) const { return std::sqrt(c.rel_sd * c.rel_sd + o.meas * o.meas); }

  // Sum over observations of w log(bg + sum_j pi_j N(u + log h; m_j, s_ij)).
  double LogLikelihood(double u) const {
    double sum = 0;
    std::vector<double> terms(comps_.size());
    const double s = std::exp(u);
    for (const auto& o : obs_) {
      double best = log_bg_;
      for (std::size_t j = 0; j < comps_.size(); ++j) {
        const Component& c = comps_[j];
        terms[j] = std::log(c.pi) + LogNormalPdf(u + o.log_h, c.log_mean, Sd(o, c)) + SizeTerm(o, c, s);
        best = std::max(best, terms[j]);
      }
      double acc = std::exp(log_bg_ - best);
      for (double t : terms) acc += std::exp(t - best);
      sum += o.weight * (best + std::log(acc));
    }
    return sum;
  }
  double BackgroundLogLikelihood() const {
    double sum = 0;
    for (const auto& o : obs_) sum += o.weight * log_bg_;
    return sum;
  }

  // The component that explains observation i best at u, or -1 for the background.
  int Assign(std::size_t i, double u) const {
    const Observation& o = obs_[i];
    int best = -1;
    double best_t = log_bg_;
    for (std::size_t j = 0; j < comps_.size(); ++j) {
      const Component& c = comps_[j];
      const double s = Sd(o, c);
      if (std::abs(u + o.log_h - c.log_mean) > kGate * s) continue;
      const double t = std::log(c.pi) + LogNormalPdf(u + o.log_h, c.log_mean, s) + SizeTerm(o, c, std::exp(u));
      if (t > best_t) {
        best_t = t;
        best = static_cast<int>(j);
      }
    }
    return best;
  }

 private:
  std::vector<Observation> obs_;
  std::vector<Component> comps_;
  double log_bg_;
};

double RoomLogPrior(double u, const ScaleContext& ctx, double median_camera) {
  double lp = 0;
  if (ctx.ceiling_height > 0) {
    const double z = (u + std::log(ctx.ceiling_height) - kCeilingLogMean) / kCeilingLogSd;
    lp += -0.5 * z * z;
  }
  if (median_camera > 0) {
    const double z = (u + std::log(median_camera) - kCameraLogMean) / kCameraLogSd;
    lp += -0.5 * z * z;
  }
  return lp;
}

struct Refined {
  double u = 0, rel_sigma = 0;
  std::vector<int> assignment;        // per observation: component or -1
  std::vector<double> obs_weight;     // share in the estimate
  int assigned = 0;
};

// Per-class combination at a fixed assignment, iterated until the assignment settles.
Refined RefineMode(const Mixture& mix, const std::vector<FurniturePrior>& classes, double u0, double rho) {
  Refined r;
  r.u = u0;
  const auto& obs = mix.obs();
  for (int iter = 0; iter < 20; ++iter) {
    std::vector<int> assign(obs.size());
    for (std::size_t i = 0; i < obs.size(); ++i) assign[i] = mix.Assign(i, r.u);
    // Groups: one per component (a class, or one of its marks).
    std::map<int, ClassGroup> groups;
    std::map<int, std::vector<std::size_t>> members;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (assign[i] < 0) continue;
      const Component& c = mix.comps()[assign[i]];
      ClassGroup& g = groups[assign[i]];
      g.prior_mean = c.mean;
      g.prior_sd = c.sd;
      g.heights.push_back(obs[i].height);
      g.weights.push_back(obs[i].weight * std::sqrt(obs[i].points));
      g.meas_rel_sd.push_back(obs[i].meas);
      members[assign[i]].push_back(i);
    }
    (void)classes;
    if (groups.empty()) {
      r.assignment = assign;
      r.assigned = 0;
      return r;
    }
    std::vector<ClassGroup> list;
    std::vector<int> keys;
    for (auto& [k, g] : groups) {
      keys.push_back(k);
      list.push_back(g);
    }
    const CombinedScale cs = CombineClassGroups(list, rho);
    const double u_new = std::log(cs.scale);
    r.obs_weight.assign(obs.size(), 0.0);
    for (std::size_t g = 0; g < keys.size(); ++g) {
      double n = 0;
      for (std::size_t i : members[keys[g]]) n += obs[i].weight * std::sqrt(obs[i].points);
      for (std::size_t i : members[keys[g]])
        r.obs_weight[i] = cs.group_weight[g] * obs[i].weight * std::sqrt(obs[i].points) / n;
    }
    // Classes that disagree more than their priors allow widen the interval (Birge ratio).
    r.rel_sigma = cs.rel_sigma * (cs.dof > 0 ? std::sqrt(std::max(1.0, cs.chi2 / cs.dof)) : 1.0);
    const bool settled = assign == r.assignment && std::abs(u_new - r.u) < 1e-9;
    r.assignment = assign;
    r.u = u_new;
    r.assigned = static_cast<int>(std::count_if(assign.begin(), assign.end(), [](int a) { return a >= 0; }));
    if (settled) break;
  }
  return r;
}

std::string Explain(const Mixture& mix, const std::vector<FurniturePrior>& classes, const std::vector<int>& assignment) {
  std::map<std::string, int> counts;
  for (int a : assignment)
    if (a >= 0) ++counts[classes[mix.comps()[a].cls].name];
  std::string s;
  for (const auto& [name, n] : counts) s += (s.empty() ? "" : ", ") + std::to_string(n) + " " + name;
  return s.empty() ? "nothing" : s;
}

}  // namespace

ScaleEstimate EstimateScale(const std::vector<PlaneSegment>& segments, const ScaleContext& ctx,
                            const PriorTable& priors, const ScaleOptions& opt) {
  // A floor seen only in parts (a plain floor under a camera looking at desks reconstructs
  // sparsely) is used when the cameras confirm it below; checked once the scale is known.
  const bool partial_floor = opt.require_floor && !ctx.floor_found && ctx.floor_share >= opt.min_partial_floor_share &&
                             ctx.camera_heights.size() >= 3;
  if (opt.require_floor && !ctx.floor_found && !partial_floor)
    throw Error(ErrorKind::kScaleUndetermined,
                "scale undetermined: no floor was found, so no heights above the floor can be measured");

  // Enabled classes and their mixture components.
  std::vector<FurniturePrior> classes;
  for (const auto& c : priors.classes)
    if (c.enabled && c.surface != PriorSurface::kPoint) classes.push_back(c);
  double total_w = 0;
  for (const auto& c : classes) total_w += c.weight;
  if (classes.empty() || total_w <= 0) throw Error(ErrorKind::kScaleUndetermined, "scale undetermined: no furniture class is enabled");
  const bool want_doors = std::any_of(classes.begin(), classes.end(),
                                      [](const FurniturePrior& c) { return c.surface == PriorSurface::kVerticalTop; });
  std::vector<Component> horizontal_comps, door_comps;
  for (std::size_t k = 0; k < classes.size(); ++k) {
    const FurniturePrior& c = classes[k];
    const double pi = (1 - priors.background_weight) * c.weight / total_w;
    auto& out = c.surface == PriorSurface::kVerticalTop ? door_comps : horizontal_comps;
    if (c.marks.empty()) {
      out.push_back({static_cast<int>(k), c.mean, c.sd, std::log(c.mean), c.sd / c.mean, pi, c.min_length, c.min_width, c.max_length,
                       c.max_width});
    } else {
      for (double m : c.marks)
        out.push_back({static_cast<int>(k), m, c.mark_sd, std::log(m), c.mark_sd / m, pi / c.marks.size(), c.min_length,
                       c.min_width, c.max_length, c.max_width});
    }
  }

  // The underside of a slab (a table top seen from below, as laser scans and low cameras see it)
  // is a horizontal segment just below a top of the same footprint: not a furniture height.
  std::vector<bool> underside(segments.size(), false);
  for (std::size_t b = 0; b < segments.size(); ++b) {
    const PlaneSegment& lo = segments[b];
    if (lo.kind != SegmentClass::kHorizontal || lo.is_floor || lo.is_ceiling || lo.extent[0] <= 0) continue;
    for (const auto& hi : segments) {
      if (&hi == &lo || hi.kind != SegmentClass::kHorizontal || hi.is_ceiling || hi.is_floor) continue;
      const double gap = hi.height - lo.height;
      if (gap <= 0 || gap > 0.15 * hi.height) continue;
      const double reach = 0.25 * std::min(hi.extent[0], lo.extent[0]);
      if ((hi.centroid - lo.centroid).head<2>().norm() > reach) continue;
      if (std::abs(hi.extent[0] - lo.extent[0]) > 0.3 * hi.extent[0] || std::abs(hi.extent[1] - lo.extent[1]) > 0.3 * hi.extent[1])
        continue;
      underside[b] = true;
      break;
    }
  }

  // Candidate observations: horizontal surfaces above the floor, and floor-standing doors.
  std::vector<Observation> obs;
  std::vector<bool> is_door;
  std::size_t horizontal = 0;
  for (std::size_t si = 0; si < segments.size(); ++si) {
    const PlaneSegment& s = segments[si];
    if (s.is_floor || s.is_ceiling || s.num_points < opt.min_points || underside[si]) continue;
    Observation o;
    o.segment = s.id;
    o.weight = std::min(1.0, static_cast<double>(s.num_points) / opt.min_weight_points);
    o.points = static_cast<double>(s.num_points);
    if (s.kind == SegmentClass::kHorizontal && s.height > 0) {
      if (ctx.ceiling_height > 0 && s.height > 0.97 * ctx.ceiling_height) continue;
      o.height = s.height;
      o.length = s.extent[0];
      o.width = s.extent[1];
      o.meas = std::min(0.05, 0.5 * s.height_spread / s.height) + 0.002;
      obs.push_back(o);
      is_door.push_back(false);
      ++horizontal;
    } else if (want_doors && s.kind == SegmentClass::kVertical && s.extent[1] > 0) {
      // Door leaf: taller than wide (2-3.5 x), standing on the floor, below the ceiling.
      const double tall = s.extent[0], wide = s.extent[1];
      const double top = s.centroid.z() + 0.5 * tall, bottom = s.centroid.z() - 0.5 * tall;
      if (tall / wide < 1.9 || tall / wide > 3.5 || std::abs(bottom) > 0.05 * top) continue;
      if (ctx.ceiling_height > 0 && top > 0.93 * ctx.ceiling_height) continue;
      o.height = top;
      o.meas = 0.01;
      obs.push_back(o);
      is_door.push_back(true);
    }
  }
  if (horizontal == 0)
    throw Error(ErrorKind::kScaleUndetermined,
                "scale undetermined: no horizontal surfaces above the floor (seats, table tops, counters) were found");
  for (auto& o : obs) o.log_h = std::log(o.height);

  // Doors are matched only against door priors: their log heights and the door components
  // are shifted far away, so one mixture holds both kinds and they never mix.
  constexpr double kShift = 100.0;
  std::vector<Observation> all;
  std::vector<Component> all_comps = horizontal_comps;
  bool doors = false;
  for (std::size_t i = 0; i < obs.size(); ++i)
    if (!is_door[i]) all.push_back(obs[i]);
  if (!door_comps.empty()) {
    for (std::size_t i = 0; i < obs.size(); ++i)
      if (is_door[i]) {
        Observation o = obs[i];
        o.log_h += kShift;
        all.push_back(o);
        doors = true;
      }
    for (auto c : door_comps) {
      c.log_mean += kShift;
      all_comps.push_back(c);
    }
  }
  const Mixture mix(all, all_comps, priors.background_weight);

  // Grid over u covering every candidate alignment of an observation with a prior of its kind.
  double umin = std::numeric_limits<double>::max(), umax = -umin;
  for (const auto& o : all)
    for (const auto& c : all_comps) {
      const double d = c.log_mean - o.log_h;
      if (std::abs(d) > kShift / 2) continue;
      umin = std::min(umin, d);
      umax = std::max(umax, d);
    }
  (void)doors;
  umin -= 0.3;
  umax += 0.3;

  std::vector<double> heights_cam = ctx.camera_heights;
  double median_camera = 0;
  heights_cam.erase(std::remove_if(heights_cam.begin(), heights_cam.end(), [](double h) { return !(h > 0); }),
                    heights_cam.end());
  if (heights_cam.size() >= 3) {
    std::nth_element(heights_cam.begin(), heights_cam.begin() + heights_cam.size() / 2, heights_cam.end());
    median_camera = heights_cam[heights_cam.size() / 2];
  }
  const std::string partial_seen =
      "the floor was seen only in parts (" + Fmt(100 * ctx.floor_share, 2) + " % of the cloud)";
  if (partial_floor) {
    // Only scales that put the cameras where hand-held cameras are held above a floor.
    const double lo = median_camera > 0 ? std::log(opt.min_camera_height_m / median_camera) : umax;
    const double hi = median_camera > 0 ? std::log(opt.max_camera_height_m / median_camera) : umin;
    umin = std::max(umin, lo);
    umax = std::min(umax, hi);
    if (!(umax > umin))
      throw Error(ErrorKind::kScaleUndetermined,
                  "scale undetermined: " + partial_seen + " and no furniture scale puts the cameras " +
                      Fmt(opt.min_camera_height_m) + "-" + Fmt(opt.max_camera_height_m) + " m above it");
  }
  const double step = std::max(opt.grid_step, (umax - umin) / 200000.0);
  const std::size_t n = static_cast<std::size_t>(std::ceil((umax - umin) / step)) + 1;

  const double base = mix.BackgroundLogLikelihood();
  std::vector<double> lp(n), room(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = umin + step * static_cast<double>(i);
    room[i] = opt.use_room_priors ? RoomLogPrior(u, ctx, median_camera) : 0.0;
    lp[i] = mix.LogLikelihood(u) + room[i];
  }

  // Local maxima, merged unless separated by a valley of at least 1 nat.
  std::vector<std::size_t> peaks;
  for (std::size_t i = 1; i + 1 < n; ++i)
    if (lp[i] > lp[i - 1] && lp[i] >= lp[i + 1] && lp[i] - room[i] - base > 1.0) peaks.push_back(i);
  bool merged = true;
  while (merged && peaks.size() > 1) {
    merged = false;
    for (std::size_t p = 0; p + 1 < peaks.size(); ++p) {
      const std::size_t a = peaks[p], b = peaks[p + 1];
      const double valley = *std::min_element(lp.begin() + a, lp.begin() + b + 1);
      if (valley > std::min(lp[a], lp[b]) - 1.0) {
        peaks.erase(peaks.begin() + (lp[a] >= lp[b] ? p + 1 : p));
        merged = true;
        break;
      }
    }
  }
  if (peaks.empty()) {
    std::string hs;
    int shown = 0;
    for (const auto& o : obs)
      if (shown++ < 8) hs += (hs.empty() ? "" : ", ") + Fmt(o.height);
    throw Error(ErrorKind::kScaleUndetermined,
                "scale undetermined: " +
                    (partial_floor ? partial_seen + " and, at the scales that put the cameras " +
                                         Fmt(opt.min_camera_height_m) + "-" + Fmt(opt.max_camera_height_m) +
                                         " m above it, "
                                   : std::string()) +
                    "no two segment heights fit the furniture priors at one scale (" +
                    std::to_string(obs.size()) + " horizontal segments at heights " + hs + " model units)");
  }

  // Posterior share of each mode: furniture-explained mass in its basin.
  const double top = *std::max_element(lp.begin(), lp.end());
  std::vector<double> mass(peaks.size(), 0.0);
  for (std::size_t p = 0; p < peaks.size(); ++p) {
    std::size_t lo = 0, hi = n - 1;
    if (p > 0) lo = std::min_element(lp.begin() + peaks[p - 1], lp.begin() + peaks[p] + 1) - lp.begin();
    if (p + 1 < peaks.size()) hi = std::min_element(lp.begin() + peaks[p], lp.begin() + peaks[p + 1] + 1) - lp.begin();
    for (std::size_t i = lo; i <= hi; ++i) mass[p] += std::max(0.0, std::exp(lp[i] - top) - std::exp(base + room[i] - top));
  }
  double total = 0;
  for (double m : mass) total += m;
  std::vector<std::size_t> order(peaks.size());
  for (std::size_t p = 0; p < order.size(); ++p) order[p] = p;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return mass[a] > mass[b]; });

  ScaleEstimate est;
  est.region = priors.region;
  Refined best;
  for (std::size_t rank = 0; rank < order.size() && rank < 6; ++rank) {
    const std::size_t p = order[rank];
    const double share = total > 0 ? mass[p] / total : 0;
    if (rank > 0 && share < 0.005) break;
    const double u0 = umin + step * static_cast<double>(peaks[p]);
    const Refined r = RefineMode(mix, classes, u0, opt.class_correlation);
    if (rank == 0) best = r;
    ScaleMode m;
    m.scale = std::exp(rank == 0 ? r.u : u0);
    m.posterior = share;
    m.assigned = r.assigned;
    m.explanation = Explain(mix, classes, r.assignment);
    est.modes.push_back(m);
  }
  // Undetermined: too little evidence, or several scales explain the heights about equally.
  if (best.assigned < opt.min_assigned) {
    throw Error(ErrorKind::kScaleUndetermined,
                "scale undetermined: only " + std::to_string(best.assigned) + " segment" +
                    (best.assigned == 1 ? "" : "s") + " fit a furniture class (" + est.modes[0].explanation +
                    "); at least " + std::to_string(opt.min_assigned) + " are needed");
  }
  if (est.modes[0].posterior < opt.min_mode_posterior) {
    std::string alts;
    for (std::size_t i = 0; i < est.modes.size() && i < 3; ++i)
      alts += (alts.empty() ? "" : "; ") + Fmt(est.modes[i].scale, 4) + " (p " + Fmt(est.modes[i].posterior, 2) +
              ", " + est.modes[i].explanation + ")";
    throw Error(ErrorKind::kScaleUndetermined,
                "scale undetermined: the heights fit several scales about equally (" + alts +
                    "); a second kind of furniture would decide");
  }

  est.scale = std::exp(best.u);
  if (partial_floor) {
    // The refined mode can drift just outside the window the search was limited to.
    const double cam_m = median_camera * est.scale;
    if (!(cam_m >= opt.min_camera_height_m && cam_m <= opt.max_camera_height_m))
      throw Error(ErrorKind::kScaleUndetermined,
                  "scale undetermined: " + partial_seen + " and the cameras at the best scale (" + est.modes[0].explanation +
                      ") stand " + Fmt(cam_m) + " m above it, not where hand-held cameras are held (" +
                      Fmt(opt.min_camera_height_m) + "-" + Fmt(opt.max_camera_height_m) + " m)");
    est.warnings.push_back(partial_seen + "; taken as the floor because the cameras stand " + Fmt(cam_m) + " m above it");
  }
  est.rel_sigma = best.rel_sigma;
  est.lo95 = std::exp(best.u - 1.959963984540054 * best.rel_sigma);
  est.hi95 = std::exp(best.u + 1.959963984540054 * best.rel_sigma);
  for (std::size_t i = 0; i < all.size(); ++i) {
    ScaleEvidence e;
    e.segment = all[i].segment;
    e.height_model = all[i].height;
    e.height_m = all[i].height * est.scale;
    const int a = best.assignment[i];
    if (a >= 0) {
      const Component& c = all_comps[a];
      e.cls = classes[c.cls].name;
      e.prior_mean_m = c.mean;
      e.prior_sigma_m = c.sd;
      e.weight = best.obs_weight[i];
    } else {
      e.cls = "background";
    }
    est.evidence.push_back(e);
  }
  return est;
}

}  // namespace metricsfm
