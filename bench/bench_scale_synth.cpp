// Benchmark: the scale stage on synthetic rooms (scan + truth cameras, random similarity),
// through the production align and segment stages. Prints per-room errors and the summary
// (median |scale error|, oracle, 95 % coverage, time). Usage:
//   bench_scale_synth [exact|drawn] [seeds] [first_seed] [spacing_m] [verbose]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "metricsfm/error.hpp"
#include "metricsfm/progress.hpp"
#include "support/metric_case.hpp"
#include "support/scene_segments.hpp"

using namespace metricsfm;

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "exact";
  const int seeds = argc > 2 ? std::atoi(argv[2]) : 20;
  const int first = argc > 3 ? std::atoi(argv[3]) : 1;
  const double spacing = argc > 4 ? std::atof(argv[4]) : 0.03;
  const bool verbose = argc > 5;
  Progress::SetEnabled(false);
  const PriorTable priors = BundledPriors();
  std::mt19937_64 rng(static_cast<std::uint64_t>(first) * 7919);
  std::vector<double> err, oracle;
  int covered = 0, refused = 0;
  const auto dir = std::filesystem::temp_directory_path() / ("bench_scale_synth-" + std::to_string(getpid()));
  double seconds = 0;
  for (int seed = first; seed < first + seeds; ++seed) {
    SynthConfig cfg;
    cfg.seed = static_cast<std::uint64_t>(seed);
    cfg.distractors = mode != "exact";
    cfg.heights = test::HeightsFromPriors(priors, mode == "exact");
    const test::MetricCase c = test::MakeMetricCase(cfg, spacing, test::RandomInputTransform(rng, 0.05, 20));
    const double truth = 1 / c.to_input.scale;
    ScaleInputs in;
    in.scene = &c.aligned;
    in.model = &c.cameras;
    const double orc = std::abs(test::OracleScale(c.scene, priors, 1.0, ScaleOptions{}.class_correlation) - 1);
    oracle.push_back(orc);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const MetricResult r = ComputeMetric(in, MetricOptions{});
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double e = r.input_to_metric.scale / truth - 1;
      err.push_back(std::abs(e));
      const bool cov = r.lo95 <= truth && truth <= r.hi95;
      covered += cov;
      std::printf("seed %3d  err %+7.3f %%  sigma %.3f %%  oracle %.3f %%  %s%s\n", seed, 100 * e,
                  100 * r.scale_sigma / r.input_to_metric.scale, 100 * orc, r.estimate.modes[0].explanation.c_str(),
                  cov ? "" : "  OUTSIDE 95%");
      if (verbose) {
        const double floor_err = c.aligned.alignment.floor_offset;
        (void)floor_err;
        for (const auto& s : c.aligned.segmentation.segments) {
          if (s.kind != SegmentClass::kHorizontal) continue;
          const char* cls = "background";
          for (const auto& ev : r.estimate.evidence)
            if (ev.segment == s.id && ev.weight > 0) cls = ev.cls.c_str();
          std::printf("    seg %3d  h %.3f m (true scale)  spread %.3f  n %6zu  ext %.2f x %.2f  %s%s\n", s.id,
                      s.height * truth, s.height_spread * truth, s.num_points, s.extent[0] * truth, s.extent[1] * truth,
                      cls, s.is_floor ? " FLOOR" : (s.is_ceiling ? " CEILING" : ""));
        }
      }
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kScaleUndetermined) throw;
      ++refused;
      err.push_back(1.0);
      std::printf("seed %3d  refused: %s\n", seed, e.what());
    }
  }
  std::filesystem::remove_all(dir);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("%s heights, %d rooms, spacing %.3f m: median |err| %.3f %%, oracle %.3f %% (ratio %.2f), "
              "95 %% coverage %.2f, refused %d, scale stage %.2f s/room\n",
              mode.c_str(), seeds, spacing, 100 * median(err), 100 * median(oracle), median(err) / median(oracle),
              static_cast<double>(covered) / seeds, refused, seconds / seeds);
  return 0;
}
