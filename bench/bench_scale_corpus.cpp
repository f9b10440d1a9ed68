// The scale corpus (issue #15): generated rooms of every kind the generator furnishes, their
// furniture heights drawn from spreads measured apart from the priors table, each seen as a
// camera-less laser scan with a partly captured ceiling and as the same scan with the hand-held
// cameras' poses, moved by a random similarity, then aligned, segmented and scaled by the
// production stages. Per room: answered (ok), ambiguous (the best reading, asked for) or refused,
// the error, whether the 95 % interval holds the truth, the posterior, and the oracle: the same
// priors on the true heights of the standard pieces, combined by plain per-class averaging (not
// the estimator's combiner), and whether it could decide at all (two standard kinds of height present).
//
// Usage: bench_scale_corpus [rooms_per_kind] [first_seed] [spacing_m] [verbose]
// Prints one line per room and variant, then the summary and the posterior calibration table.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "metricsfm/align.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/geometry/transform.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/refine.hpp"
#include "metricsfm/segment.hpp"
#include "metricsfm/synth.hpp"
#include "support/random_transforms.hpp"
#include "support/truth_model.hpp"
#include "support/scene_segments.hpp"
#include "support/synth_room.hpp"

using namespace metricsfm;

namespace {

// Laser scans rarely hold the whole ceiling: keep only a random rectangle holding `share` of it.
PointCloud PartialCeiling(const PointCloud& scan, const SynthScene& scene, double share, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  const double side = std::sqrt(share);
  const double w = side * scene.width, d = side * scene.depth;
  const double x0 = u(rng) * (scene.width - w), y0 = u(rng) * (scene.depth - d);
  return test::KeepCeilingInside(scan, scene, {x0, y0}, {x0 + w, y0 + d});
}

struct Oracle {
  double error = 0;  // relative scale error
  bool decides = false;
  std::string classes;
};

// The priors applied to the true heights: per class the mean log ratio, classes averaged plainly.
Oracle PlainOracle(const SynthScene& scene, const PriorTable& priors) {
  std::map<std::string, std::vector<double>> ratios;
  for (const auto& o : scene.objects) {
    const std::string cls = test::PriorClassOf(o.cls);
    const FurniturePrior* p = cls.empty() ? nullptr : priors.Find(cls);
    if (p && p->enabled) ratios[cls].push_back(std::log(p->mean / o.top_height));
  }
  Oracle out;
  double sum = 0;
  std::size_t pieces = 0;
  for (const auto& [cls, r] : ratios) {
    double m = 0;
    for (double x : r) m += x;
    sum += m / r.size();
    pieces += r.size();
    out.classes += (out.classes.empty() ? "" : "+") + cls;
  }
  // Deciding takes two kinds of height (the estimator's min_height_ratio): seats and sofas alone do not.
  double lo = 0, hi = 0;
  for (const auto& [cls, r] : ratios) {
    const double m = priors.Find(cls)->mean;
    lo = lo > 0 ? std::min(lo, m) : m;
    hi = std::max(hi, m);
  }
  out.decides = pieces >= 2 && lo > 0 && hi / lo >= ScaleOptions{}.min_height_ratio;
  out.error = ratios.empty() ? 0 : std::exp(sum / ratios.size()) - 1;
  return out;
}

struct Row {
  std::string kind, variant, status;  // status: ok, ambiguous, refused
  std::string reading;                // the chosen reading's classes with their true heights, or the refusal
  int seed = 0;
  double error = 0, posterior = 0;
  bool covered = false;
  double miss = 0;  // how far the truth lies outside the interval, relative
  bool up_wrong = false;  // the alignment's up more than 10 degrees from the truth
  Oracle oracle;
};

// METRICSFM_CORPUS_SET="class_correlation=0.5,min_mode_posterior=0.7,background_weight=0.3,refine=0": one
// corpus run per setting, to walk a default and see which survive the corpus (docs/benchmarks.md).
void ApplySettings(const char* spec, MetricOptions& mo, SegmentOptions& seg) {
  ScaleOptions& so = mo.scale;
  PriorTable& priors = mo.priors;
  std::string rest = spec ? spec : "";
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string item = rest.substr(0, comma);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    const std::size_t eq = item.find('=');
    const std::string key = item.substr(0, eq);
    const double v = eq == std::string::npos ? NAN : std::atof(item.c_str() + eq + 1);
    if (key == "class_correlation") so.class_correlation = v;
    else if (key == "min_mode_posterior") so.min_mode_posterior = v;
    else if (key == "max_rel_sigma") so.max_rel_sigma = v;
    else if (key == "max_surface_tilt_deg") so.max_surface_tilt_deg = v;
    else if (key == "min_height_ratio") so.min_height_ratio = v;
    else if (key == "use_room_priors") so.use_room_priors = v != 0;
    else if (key == "use_side_cover") so.use_side_cover = v != 0;
    else if (key == "background_weight") priors.background_weight = v;
    else if (key == "refine") mo.refine = v != 0;  // 0: the estimator's scale as it is, no Ceres refinement
    else if (key == "seg.ceiling_min_plan_span") seg.ceiling_min_plan_span = v;
    else if (key == "seg.ceiling_max_above_share") seg.ceiling_max_above_share = v;
    else if (key.rfind("sd.", 0) == 0 || key.rfind("mean.", 0) == 0) {  // one class's spread or mean, metres
      const bool sd = key[0] == 's';
      const std::string cls = key.substr(sd ? 3 : 5);
      auto it = std::find_if(priors.classes.begin(), priors.classes.end(), [&](const FurniturePrior& c) { return c.name == cls; });
      if (it == priors.classes.end() || !(v > 0)) throw Error(ErrorKind::kUsage, "METRICSFM_CORPUS_SET: no class \"" + cls + "\" or not a positive value");
      (sd ? it->sd : it->mean) = v;
    } else throw Error(ErrorKind::kUsage, "METRICSFM_CORPUS_SET: unknown setting \"" + key + "\"");
  }
  so.Check();
  seg.Check();
}

Row ScaleOne(const PointCloud& cloud, const Reconstruction* cameras, const Similarity& to_input, const PriorTable& priors,
             const std::string& name) {
  Row r;
  AlignOptions ao;
  ao.threads = 2;
  SegmentOptions so;
  so.threads = 2;
  MetricOptions mo;
  mo.priors = priors;
  ApplySettings(std::getenv("METRICSFM_CORPUS_SET"), mo, so);
  const double truth = 1 / to_input.scale;
  try {
    const AlignedScene aligned = AlignAndSegment(cloud, cameras, ao, so, name);
    const Eigen::Vector3d true_up = (to_input.rotation * Eigen::Vector3d::UnitZ()).normalized();
    r.up_wrong = aligned.alignment.up_input.dot(true_up) < std::cos(10 * M_PI / 180);
    if (std::getenv("METRICSFM_CORPUS_SEGMENTS"))  // every horizontal segment, in metres
      for (const auto& sg : aligned.segmentation.segments)
        if (sg.kind == SegmentClass::kHorizontal)
          std::printf("    seg %3d h %.3f n %6zu ext %.2f x %.2f%s\n", sg.id, sg.height * truth, sg.num_points,
                      sg.extent[0] * truth, sg.extent[1] * truth, sg.is_floor ? " FLOOR" : (sg.is_ceiling ? " CEILING" : ""));
    ScaleInputs in;
    in.scene = &aligned;
    in.model = cameras;
    mo.scale.accept_best = true;
    const MetricResult m = ComputeMetric(in, mo);
    r.status = m.status;
    r.error = m.input_to_metric.scale / truth - 1;
    r.posterior = m.estimate.modes.empty() ? 1 : m.estimate.modes[0].posterior;
    r.covered = m.lo95 <= truth && truth <= m.hi95;
    r.miss = r.covered ? 0 : std::min(std::abs(m.lo95 / truth - 1), std::abs(m.hi95 / truth - 1));
    char buf[96];
    for (std::size_t k = 1; k < m.estimate.modes.size() && k < 4; ++k) {
      std::snprintf(buf, sizeof buf, " [alt x%.3f p %.3f %s]", m.estimate.modes[k].scale / m.estimate.scale,
                    m.estimate.modes[k].posterior, m.estimate.modes[k].explanation.c_str());
      r.reading += buf;
    }
    for (const auto& ev : m.estimate.evidence)
      if (ev.weight > 0) {
        std::snprintf(buf, sizeof buf, " %s@%.3f", ev.cls.c_str(), ev.height_model * truth);
        r.reading += buf;
      }
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kScaleUndetermined && e.kind() != ErrorKind::kBadInput) throw;
    r.status = "refused";
    r.reading = e.what();
  }
  return r;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double x = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(x);
  return i + 1 < v.size() ? v[i] + (x - i) * (v[i + 1] - v[i]) : v.back();
}

void Summary(const std::vector<Row>& rows, const std::string& variant) {
  int n = 0, decidable = 0, answered_decidable = 0, answered = 0, wrong = 0, covered = 0, far_miss = 0;
  int nonstandard = 0, nonstandard_refused = 0, up_wrong = 0;
  std::vector<double> err, orc;
  for (const auto& r : rows) {
    if (r.variant != variant) continue;
    ++n;
    up_wrong += r.up_wrong;
    const bool ok = r.status == "ok";
    if (r.kind == "nonstandard") {
      ++nonstandard;
      nonstandard_refused += !ok;
    }
    if (r.oracle.decides) ++decidable;
    if (!ok) continue;
    ++answered;
    covered += r.covered;
    wrong += std::abs(r.error) > 0.05;
    far_miss += r.miss > 0.02;
    if (r.oracle.decides) {
      ++answered_decidable;
      err.push_back(std::abs(r.error));
      orc.push_back(std::abs(r.oracle.error));
    }
  }
  std::printf("%-12s rooms %d | oracle decides %d, answered %d (%.0f %%) | median |err| %.2f %% p90 %.2f %% "
              "(oracle %.2f / %.2f %%) | wrong (>5 %%) %d of %d rooms | 95 %% cover %d of %d answered | "
              "intervals missing by > 2 %%: %d | nonstandard refused %d of %d | up wrong %d\n",
              variant.c_str(), n, decidable, answered_decidable, decidable ? 100.0 * answered_decidable / decidable : 0.0,
              100 * Quantile(err, 0.5), 100 * Quantile(err, 0.9), 100 * Quantile(orc, 0.5), 100 * Quantile(orc, 0.9),
              wrong, n, covered, answered, far_miss, nonstandard_refused, nonstandard, up_wrong);
}

// Posterior of the chosen reading (answered and ambiguous alike, then answered only) against how
// often the reading was right: the right classes (|error| <= 10 %, half the distance to the
// nearest other reading: tables and counters are 23 % apart), and within 5 %.
void Calibration(const std::vector<Row>& rows) {
  const double edges[] = {0, 0.5, 0.6, 0.8, 0.9, 0.95, 0.99, 1.0001};
  std::printf("calibration: posterior bin | readings | right reading (|err| <= 10 %%) | within 5 %% | ok only: readings | right\n");
  for (int b = 0; b + 1 < 8; ++b) {
    int k = 0, right = 0, close = 0, k_ok = 0, right_ok = 0;
    for (const auto& r : rows)
      if (r.status != "refused" && r.posterior >= edges[b] && r.posterior < edges[b + 1]) {
        const bool is_right = std::abs(r.error) <= 0.10;
        ++k;
        right += is_right;
        close += std::abs(r.error) <= 0.05;
        k_ok += r.status == "ok";
        right_ok += r.status == "ok" && is_right;
      }
    if (k)
      std::printf("  [%.2f, %.2f)  %3d  %3d (%.0f %%)  %3d (%.0f %%)  %3d  %3d (%.0f %%)\n", edges[b],
                  std::min(1.0, edges[b + 1]), k, right, 100.0 * right / k, close, 100.0 * close / k, k_ok, right_ok,
                  k_ok ? 100.0 * right_ok / k_ok : 0.0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int per_kind = argc > 1 ? std::atoi(argv[1]) : 8;
  const int first = argc > 2 ? std::atoi(argv[2]) : 1;
  const double spacing = argc > 3 ? std::atof(argv[3]) : 0.03;
  const bool verbose = argc > 4;
  Progress::SetEnabled(false);
  // METRICSFM_PRIORS: another priors table (to compare tables on one corpus); METRICSFM_CORPUS_KIND:
  // one room kind only.
  const char* priors_file = std::getenv("METRICSFM_PRIORS");
  const PriorTable priors = priors_file ? LoadPriors(priors_file, "") : BundledPriors();
  const char* only_kind = std::getenv("METRICSFM_CORPUS_KIND");
  const RoomKind kinds[] = {RoomKind::kOffice,  RoomKind::kMeeting, RoomKind::kKitchenDiner, RoomKind::kLiving,
                            RoomKind::kBedroom, RoomKind::kSparse,  RoomKind::kCluttered,    RoomKind::kNonStandard};
  std::vector<Row> rows;
  const auto t0 = std::chrono::steady_clock::now();
  for (RoomKind kind : kinds)
    for (int seed = first; seed < first + per_kind; ++seed) {
      if (only_kind && std::string(only_kind) != RoomKindName(kind)) continue;
      SynthConfig cfg;
      cfg.seed = static_cast<std::uint64_t>(seed) + 1000 * static_cast<std::uint64_t>(kind);
      cfg.room_kind = kind;
      cfg.min_width = 3.0;
      cfg.max_width = 7.0;
      cfg.heights = SurveyedFurnitureHeights();  // measured apart from the priors
      const SynthScene scene = GenerateScene(cfg);
      std::mt19937_64 rng(cfg.seed * 7919);
      std::uniform_real_distribution<double> share(0.05, 0.5);
      const PointCloud scan = PartialCeiling(SampleScan(scene, spacing), scene, share(rng), rng);
      const Similarity to_input = test::RandomInputTransform(rng, 0.05, 20);
      const PointCloud cloud = TransformCloud(scan, to_input);
      const Reconstruction cameras = TransformModel(test::TruthModel(scene), to_input);
      const Oracle oracle = PlainOracle(scene, priors);
      for (const char* variant : {"scan", "scan+cameras"}) {
        const bool with_cameras = std::string(variant) == "scan+cameras";
        Row r = ScaleOne(cloud, with_cameras ? &cameras : nullptr, to_input, priors, RoomKindName(kind));
        r.kind = RoomKindName(kind);
        r.variant = variant;
        r.seed = static_cast<int>(cfg.seed);
        r.oracle = oracle;
        std::printf("%-13s %-5d %-12s %-9s err %+7.2f %%  p %.2f  %s  oracle %+6.2f %% %s (%s)\n", r.kind.c_str(), r.seed,
                    variant, r.status.c_str(), r.status == "refused" ? 0.0 : 100 * r.error, r.posterior,
                    r.status == "refused" ? "   " : (r.covered ? "in " : "OUT"), 100 * oracle.error,
                    oracle.decides ? "decides" : "cannot decide", oracle.classes.c_str());
        if (verbose) std::printf("    %s%s\n", r.up_wrong ? "UP WRONG " : "", r.reading.c_str());
        std::fflush(stdout);
        rows.push_back(r);
      }
    }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("--- %zu rooms x 2 variants, %.0f s\n", rows.size() / 2, seconds);
  Summary(rows, "scan");
  Summary(rows, "scan+cameras");
  Calibration(rows);
  return 0;
}
