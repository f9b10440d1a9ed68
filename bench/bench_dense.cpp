// bench_dense: the dense stage on a reconstructed synthetic room, timed and scored.
//   bench_dense WS DATASET PRESET SEED [key=value ...]
// DATASET is generated (as `metricsfm synth --preset PRESET --seed SEED` would) when it has no
// truth.json, and WS gets its sparse model (RunSparse) when it has none. Keys: max_image_size, max_image_scale, iterations, num_sources, best_sources,
// window_radius, window_step, max_cost, min_texture, min_consistent, threads, images, width,
// height (the synth overrides the dataset was made with), skip_dense=1 (score WS/dense/fused.ply).
// Prints one line of figures; run it under /usr/bin/time -v for the peak memory.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <string>

#include "metricsfm/dense.hpp"
#include "metricsfm/pipeline/dense_stage.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/pipeline/sparse_stage.hpp"
#include "metricsfm/synth.hpp"
#include "support/dense_score.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: bench_dense WS DATASET PRESET SEED [key=value ...]\n");
    return 2;
  }
  try {
    std::map<std::string, double> kv;
    for (int i = 5; i < argc; ++i) {
      const std::string a = argv[i];
      const auto eq = a.find('=');
      if (eq == std::string::npos) throw Error(ErrorKind::kUsage, "bad argument " + a);
      kv[a.substr(0, eq)] = std::stod(a.substr(eq + 1));
    }
    auto get = [&](const char* k, double def) { return kv.count(k) ? kv[k] : def; };
    DenseOptions opt;
    opt.backend = DenseBackend::kCpu;
    opt.force = true;
    MvsOptions& m = opt.mvs;
    m.max_image_size = int(get("max_image_size", m.max_image_size));
    m.max_image_scale = get("max_image_scale", m.max_image_scale);
    m.iterations = int(get("iterations", m.iterations));
    m.num_sources = int(get("num_sources", m.num_sources));
    m.best_sources = int(get("best_sources", m.best_sources));
    m.window_radius = int(get("window_radius", m.window_radius));
    m.window_step = int(get("window_step", m.window_step));
    m.max_cost = get("max_cost", m.max_cost);
    m.min_texture = get("min_texture", m.min_texture);
    m.min_consistent = int(get("min_consistent", m.min_consistent));
    m.max_relative_depth = get("max_relative_depth", m.max_relative_depth);
    m.max_reprojection_px = get("max_reprojection_px", m.max_reprojection_px);
    m.min_triangulation_angle_deg = get("min_angle", m.min_triangulation_angle_deg);
    m.plane_fill = get("plane_fill", m.plane_fill ? 1 : 0) != 0;
    m.max_planes = int(get("max_planes", m.max_planes));
    m.plane_min_share = get("plane_min_share", m.plane_min_share);
    m.plane_inlier_distance = get("plane_inlier_distance", m.plane_inlier_distance);
    m.plane_fit_max_cost = get("plane_fit_max_cost", m.plane_fit_max_cost);
    m.plane_manhattan_walls = get("plane_manhattan_walls", m.plane_manhattan_walls ? 1 : 0) != 0;
    m.plane_inner_walls = get("plane_inner_walls", m.plane_inner_walls ? 1 : 0) != 0;
    m.plane_cell = get("plane_cell", m.plane_cell);
    m.plane_close = get("plane_close", m.plane_close);
    m.plane_max_normal_deg = get("plane_max_normal_deg", m.plane_max_normal_deg);
    m.plane_free_space = get("plane_free_space", m.plane_free_space);
    m.plane_uniform_std = get("plane_uniform_std", m.plane_uniform_std);
    m.plane_max_brightness_difference = get("plane_max_brightness_difference", m.plane_max_brightness_difference);
    m.plane_min_ncc = get("plane_min_ncc", m.plane_min_ncc);
    m.plane_min_views = int(get("plane_min_views", m.plane_min_views));
    opt.fusion.max_depth_error = get("max_depth_error", opt.fusion.max_depth_error);
    opt.fusion.max_reproj_error = get("max_reproj_error", opt.fusion.max_reproj_error);
    opt.fusion.min_num_pixels = int(get("min_num_pixels", opt.fusion.min_num_pixels));
    opt.fusion.max_normal_error = get("max_normal_error", opt.fusion.max_normal_error);
    opt.threads = int(get("threads", 0));
    Workspace ws(argv[1]);
    const fs::path dataset = argv[2];
    SynthConfig cfg = SynthPreset(argv[3]);
    cfg.seed = std::stoull(argv[4]);
    cfg.num_images = int(get("images", cfg.num_images));
    cfg.width = int(get("width", cfg.width));
    cfg.height = int(get("height", cfg.height));

    if (!fs::exists(dataset / "truth.json")) WriteSynthDataset(cfg, dataset);
    if (!HasModel(ws.sparse_model())) {
      SparseOptions ro;
      ro.images = dataset / "images";
      const auto t0 = std::chrono::steady_clock::now();
      const SparseSummary rs = RunSparse(ro, ws);
      std::printf("sparse: %zu of %zu registered in %.1f s\n", rs.registered, rs.images,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    // Only the dense stage from here: CPU time is counted from this point.
    rusage before{}, kids_before{};
    getrusage(RUSAGE_SELF, &before);
    getrusage(RUSAGE_CHILDREN, &kids_before);

    DenseSummary s;
    if (get("skip_dense", 0) == 0) {
      Progress::SetEnabled(false);
      s = RunDense(opt, ws);
    }
    // CPU seconds (ours and COLMAP's children): on a shared machine wall time overstates cost.
    rusage self{}, kids{};
    getrusage(RUSAGE_SELF, &self);
    getrusage(RUSAGE_CHILDREN, &kids);
    auto secs = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
    std::printf("scene_planes=%zu plane_filled_px=%zu plane_s=%.1f\n", s.mvs.scene_planes, s.mvs.plane_filled,
                s.mvs.plane_seconds);
    std::printf("cpu_dense_s=%.1f cpu_colmap_s=%.1f photometric_px=%zu geometric_px=%zu work=%dx%d\n",
                secs(self.ru_utime) + secs(self.ru_stime) - secs(before.ru_utime) - secs(before.ru_stime), secs(kids.ru_utime) + secs(kids.ru_stime) - secs(kids_before.ru_utime) - secs(kids_before.ru_stime),
                s.mvs.valid_photometric, s.mvs.valid_geometric, s.mvs.width, s.mvs.height);
    const PointCloud fused = ReadPly(DenseLayout{ws.dense()}.fused());
    const Reconstruction model = ReadModel(ws.sparse_model());
    const test::DenseScore score =
        test::ScoreDense(fused, model, dataset / "truth.json", ReadPly(dataset / "scan.ply"), GenerateScene(cfg));
    const double n = double(std::max<std::size_t>(1, s.images));

    std::printf("images=%zu dense_s=%.1f undistort_s=%.1f stereo_s=%.1f fusion_s=%.1f per_image_s=%.2f "
                "stereo_per_image_s=%.2f %s\n",
                s.images, s.seconds, s.undistort_seconds, s.stereo_seconds, s.fusion_seconds, s.seconds / n,
                s.stereo_seconds / n, score.Text().c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_dense: %s\n", e.what());
    return ExitCode(e.kind());
  }
}
