// The mixture over u = log s: its observations (segment heights) and components (class priors,
// or their marks) from the segments and the priors table, its likelihood, in which each height
// is a component at the candidate scale or background, and the per-class refinement of one mode.
#include "mixture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <utility>

#include "metricsfm/error.hpp"

namespace metricsfm::scale_internal {
namespace {

// Background: uniform in log height over 5 cm - 5 m (shelves, clutter, windowsills, ...).
constexpr double kBackgroundLogSpan = 4.605170185988091;  // log(5 / 0.05)
constexpr double kGate = 3.0;  // a segment is assigned only within 3 sigma of a prior
// A segment smaller than 0.75 x a class's min_size at the candidate scale (occlusion allowed
// for) is unlikely to be that class: its density is multiplied by 0.02.
constexpr double kSizeSlack = 0.75;
// Occlusion only makes a surface smaller; it reads larger than its object only by a rim of edge
// points, so the largest plausible size gets a slack of its own.
constexpr double kMaxSizeSlack = 0.9;
const double kLogSmall = std::log(0.02);

// A top on legs (table, chair) leaves its outline open below; sides down toward the floor along
// most of it make a box. Up to kOpenCoverLo of the outline closed is a table (legs, a drawer unit,
// a chair pushed in): on the photo corpus's dense clouds 195 of 198 tops and seats of tables, desks
// and chairs cover under 0.35, none 0.5. From there to kOpenCoverHi the claim of an open class
// fades to the size gate's 0.02 (cabinets, counters, sideboards: 33 of 62 cover 0.35 or more).
constexpr double kOpenCoverLo = 0.35, kOpenCoverHi = 0.6;

double SidesTerm(const Observation& o, const Component& c) {
  if (!c.open_below || o.side_cover < 0) return 0;
  return kLogSmall * std::clamp((o.side_cover - kOpenCoverLo) / (kOpenCoverHi - kOpenCoverLo), 0.0, 1.0);
}

// log of the size factor of observation o for component c at scale exp(u).
double SizeGate(const Observation& o, const Component& c, double s) {
  if (o.length <= 0) return 0;
  if (o.run_length * s < kSizeSlack * c.min_length || o.run_width * s < kSizeSlack * c.min_width) return kLogSmall;
  if (c.max_length > 0 && (o.length * s > c.max_length / kMaxSizeSlack || o.width * s > c.max_width / kMaxSizeSlack))
    return kLogSmall;
  return 0;
}

// What the surface's footprint and sides say of component c, at scale exp(u).
double SizeTerm(const Observation& o, const Component& c, double s) { return SizeGate(o, c, s) + SidesTerm(o, c); }

double LogNormalPdf(double x, double m, double s) {
  const double z = (x - m) / s;
  return -0.5 * z * z - std::log(s * std::sqrt(2 * std::numbers::pi));
}

// The underside of a slab (a table top seen from below, as laser scans and low cameras see it)
// is a horizontal segment just below a top of the same footprint: not a furniture height.
std::vector<bool> FindUndersides(const std::vector<PlaneSegment>& segments) {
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
  return underside;
}

// Horizontal fragments at one height (within 1.2 % and twice their spread) whose footprints come
// within half their height of each other (45 cm at a worktop: a sink or a hob) form one run;
// each member's run extent is the run's: along the line of the members' centres, from the
// first footprint's far edge to the last's, and across, the widest member.
void FindRuns(std::vector<Observation>& obs, const std::vector<const PlaneSegment*>& segs) {
  const std::size_t n = obs.size();
  std::vector<std::size_t> root(n);
  for (std::size_t i = 0; i < n; ++i) root[i] = i;
  auto find = [&](std::size_t i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const PlaneSegment& A = *segs[a];
      const PlaneSegment& B = *segs[b];
      if (A.extent[0] <= 0 || B.extent[0] <= 0) continue;
      const double h = 0.5 * (A.height + B.height);
      if (std::abs(A.height - B.height) > 0.012 * h + 2 * std::max(A.height_spread, B.height_spread)) continue;
      const double gap = (A.centroid - B.centroid).head<2>().norm() - 0.5 * (A.extent[0] + B.extent[0]);
      if (gap <= 0.5 * h) root[find(a)] = find(b);
    }
  std::map<std::size_t, std::vector<std::size_t>> runs;
  for (std::size_t i = 0; i < n; ++i) runs[find(i)].push_back(i);
  for (const auto& [r, members] : runs) {
    double length = 0, width = 0;
    for (std::size_t i : members) {
      width = std::max(width, segs[i]->extent[1]);
      for (std::size_t j : members)
        length = std::max(length, (segs[i]->centroid - segs[j]->centroid).head<2>().norm() +
                                      0.5 * (segs[i]->extent[0] + segs[j]->extent[0]));
    }
    for (std::size_t i : members) {
      obs[i].run_length = std::max(obs[i].length, length);
      obs[i].run_width = std::max(obs[i].width, std::min(width, obs[i].run_length));
    }
  }
}

}  // namespace

// The enabled classes and their mixture components: one per class, or one per mark.
ClassComponents EnabledComponents(const PriorTable& priors) {
  ClassComponents out;
  std::vector<FurniturePrior>& classes = out.classes;
  for (const auto& c : priors.classes)
    if (c.enabled && c.surface != PriorSurface::kPoint) classes.push_back(c);
  double total_w = 0;
  for (const auto& c : classes) total_w += c.weight;
  if (classes.empty() || total_w <= 0) throw Error(ErrorKind::kScaleUndetermined, "scale undetermined: no furniture class is enabled");
  for (std::size_t k = 0; k < classes.size(); ++k) {
    const FurniturePrior& c = classes[k];
    const double pi = (1 - priors.background_weight) * c.weight / total_w;
    auto& comps = c.surface == PriorSurface::kVerticalTop ? out.doors : out.horizontal;
    const std::size_t first = comps.size();
    if (c.marks.empty()) {
      // Discrete marks are exact sizes by design; a class of one Gaussian gets its heavy tail.
      const double tw = c.tail_weight;
      comps.push_back({static_cast<int>(k), c.mean, c.sd, std::log(c.mean), c.sd / c.mean, pi * (1 - tw), c.min_length,
                       c.min_width, c.max_length, c.max_width});
      if (tw > 0) {
        const double sd = c.sd * c.tail_sd_factor;
        comps.push_back({static_cast<int>(k), c.mean, sd, std::log(c.mean), sd / c.mean, pi * tw, c.min_length,
                         c.min_width, c.max_length, c.max_width, true});
      }
    } else {
      for (double m : c.marks)
        comps.push_back({static_cast<int>(k), m, c.mark_sd, std::log(m), c.mark_sd / m, pi / c.marks.size(), c.min_length,
                         c.min_width, c.max_length, c.max_width});
    }
    for (std::size_t j = first; j < comps.size(); ++j) comps[j].open_below = c.open_below;
  }
  return out;
}

// Candidate observations: horizontal surfaces above the floor, and floor-standing doors.
Candidates FindCandidates(const std::vector<PlaneSegment>& segments, const ScaleContext& ctx, const ScaleOptions& opt,
                          bool want_doors) {
  const std::vector<bool> underside = FindUndersides(segments);
  Candidates out;
  std::vector<Observation> flat;
  std::vector<const PlaneSegment*> flat_segments;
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
      if (opt.max_surface_tilt_deg > 0 && std::abs(s.normal.z()) < std::cos(opt.max_surface_tilt_deg * std::numbers::pi / 180)) {
        ++out.tilted;
        continue;
      }
      o.height = s.height;
      o.length = s.extent[0];
      o.width = s.extent[1];
      o.meas = std::min(0.05, 0.5 * s.height_spread / s.height) + 0.002;
      if (opt.use_side_cover) o.side_cover = s.side_cover;
      // Past the ramp's middle an open class keeps under a seventh of its claim: counted as left out.
      out.boxed += o.side_cover >= 0.5 * (kOpenCoverLo + kOpenCoverHi);
      flat.push_back(o);
      flat_segments.push_back(&s);
      ++horizontal;
    } else if (want_doors && s.kind == SegmentClass::kVertical && s.extent[1] > 0) {
      // Door leaf: taller than wide (2-3.5 x), standing on the floor, below the ceiling.
      const double tall = s.extent[0], wide = s.extent[1];
      const double top = s.centroid.z() + 0.5 * tall, bottom = s.centroid.z() - 0.5 * tall;
      if (tall / wide < 1.9 || tall / wide > 3.5 || std::abs(bottom) > 0.05 * top) continue;
      if (ctx.ceiling_height > 0 && top > 0.93 * ctx.ceiling_height) continue;
      o.height = top;
      o.meas = 0.01;
      out.obs.push_back(o);
      out.is_door.push_back(true);
    }
  }
  if (horizontal == 0) {
    const std::string left_out = LeftOutNote(out, opt);
    throw Error(ErrorKind::kScaleUndetermined,
                "scale undetermined: no horizontal surfaces above the floor (seats, table tops, counters) were found" +
                    (left_out.empty() ? left_out : "; " + left_out));
  }
  FindRuns(flat, flat_segments);
  out.obs.insert(out.obs.begin(), flat.begin(), flat.end());
  out.is_door.insert(out.is_door.begin(), flat.size(), false);
  for (auto& o : out.obs) o.log_h = std::log(o.height);
  return out;
}

std::string LeftOutNote(const Candidates& cand, const ScaleOptions& opt) {
  std::string note;
  char buf[200];
  if (cand.tilted > 0) {
    std::snprintf(buf, sizeof buf,
                  "%zu horizontal surface%s tilted more than %g degrees from level %s not read as furniture "
                  "(--max-surface-tilt)",
                  cand.tilted, cand.tilted == 1 ? "" : "s", opt.max_surface_tilt_deg, cand.tilted == 1 ? "was" : "were");
    note = buf;
  }
  if (cand.boxed > 0) {
    std::snprintf(buf, sizeof buf,
                  "%zu top%s closed by sides down toward the floor, as a cabinet's, %s not read as a table top or a "
                  "seat (--no-side-cover)",
                  cand.boxed, cand.boxed == 1 ? "" : "s", cand.boxed == 1 ? "was" : "were");
    note += (note.empty() ? "" : "; ") + std::string(buf);
  }
  return note;
}

// One mixture over both kinds: horizontal observations first, then the doors shifted by kDoorShift
// (only when door priors are enabled).
Mixture BuildMixture(const Candidates& cand, const ClassComponents& cc, double background_weight) {
  std::vector<Observation> all;
  std::vector<Component> all_comps = cc.horizontal;
  for (std::size_t i = 0; i < cand.obs.size(); ++i)
    if (!cand.is_door[i]) all.push_back(cand.obs[i]);
  if (!cc.doors.empty()) {
    for (std::size_t i = 0; i < cand.obs.size(); ++i)
      if (cand.is_door[i]) {
        Observation o = cand.obs[i];
        o.log_h += kDoorShift;
        all.push_back(o);
      }
    for (auto c : cc.doors) {
      c.log_mean += kDoorShift;
      all_comps.push_back(c);
    }
  }
  return Mixture(all, all_comps, background_weight);
}

Mixture::Mixture(std::vector<Observation> obs, std::vector<Component> comps, double background_weight)
    : obs_(std::move(obs)), comps_(std::move(comps)), log_bg_(std::log(background_weight / kBackgroundLogSpan)) {}

double Mixture::Sd(const Observation& o, const Component& c) const {
  return std::sqrt(c.rel_sd * c.rel_sd + o.meas * o.meas);
}

double Mixture::LogLikelihood(double u) const {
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

double Mixture::BackgroundLogLikelihood() const {
  double sum = 0;
  for (const auto& o : obs_) sum += o.weight * log_bg_;
  return sum;
}

int Mixture::Assign(std::size_t i, double u) const {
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

Refined RefineMode(const Mixture& mix, double u0, double rho) {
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
    // A segment fits a class when its core explains it; one only in a class's tail does not count.
    r.assigned = static_cast<int>(
        std::count_if(assign.begin(), assign.end(), [&](int a) { return a >= 0 && !mix.comps()[a].tail; }));
    if (settled) break;
  }
  return r;
}

namespace {

// The heights (at `scale`) of the observations each class is assigned, by class name.
std::map<std::string, std::vector<double>> HeightsByClass(const Mixture& mix, const std::vector<FurniturePrior>& classes,
                                                          const std::vector<int>& assignment, double scale) {
  std::map<std::string, std::vector<double>> heights;
  for (std::size_t i = 0; i < assignment.size(); ++i)
    if (assignment[i] >= 0) heights[classes[mix.comps()[assignment[i]].cls].name].push_back(mix.obs()[i].height * scale);
  return heights;
}

}  // namespace

std::string Explain(const Mixture& mix, const std::vector<FurniturePrior>& classes, const std::vector<int>& assignment) {
  std::string s;
  for (const auto& [name, h] : HeightsByClass(mix, classes, assignment, 1.0))
    s += (s.empty() ? "" : ", ") + std::to_string(h.size()) + " " + name;
  return s.empty() ? "nothing" : s;
}

std::string Meaning(const Mixture& mix, const std::vector<FurniturePrior>& classes, const std::vector<int>& assignment,
                    double scale) {
  auto metres = [](double v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    return std::string(buf);
  };
  std::string s;
  for (auto& [name, h] : HeightsByClass(mix, classes, assignment, scale)) {
    std::sort(h.begin(), h.end());
    const std::string lo = metres(h.front()), hi = metres(h.back());
    s += std::string(s.empty() ? "the surfaces at " : ", those at ") + (lo == hi ? lo : lo + "-" + hi) + " m" +
         (s.empty() ? " are " : " ") + name + " (" + std::to_string(h.size()) + ")";
  }
  return s.empty() ? "nothing fits" : s;
}

}  // namespace metricsfm::scale_internal
