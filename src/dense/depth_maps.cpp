// ComputeDepthMaps: PatchMatch on every view, then geometric filtering, images spread over
// threads (one image per thread: no sharing inside a view's PatchMatch, and the load balances
// over dozens of images), written in COLMAP's format and names.
#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <fstream>
#include <mutex>
#include <thread>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/stopwatch.hpp"
#include "metricsfm/threads.hpp"
#include "mvs.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// Runs job(i) for i in [0, n) on `threads` threads, each taking the next image when it is done
// (unlike metricsfm::ParallelFor's fixed ranges: images differ in cost); rethrows the first
// exception.
void ForEachImage(int n, int threads, const std::function<void(int)>& job) {
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) {
      try {
        job(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

void WriteMaps(const DenseLayout& layout, const std::string& name, const std::string& kind,
               const dense::DepthNormal& m) {
  const fs::path dp = layout.depth_map(name, kind), np = layout.normal_map(name, kind);
  fs::create_directories(dp.parent_path());
  fs::create_directories(np.parent_path());
  WriteColmapMat(m.depth, dp);
  WriteColmapMat(m.normal, np);
}

}  // namespace

MvsSummary ComputeDepthMaps(const fs::path& dense_dir, const MvsOptions& opt) {
  const DenseLayout layout{dense_dir};
  const std::vector<dense::View> views = dense::LoadViews(dense_dir, opt);
  const int n = int(views.size());
  const int threads = std::max(1, std::min(n, EffectiveThreads(opt.threads)));
  MvsSummary summary;
  summary.images = views.size();
  summary.width = views.front().width;
  summary.height = views.front().height;

  Stopwatch step;
  std::vector<dense::DepthNormal> photometric(static_cast<std::size_t>(n));
  {
    Progress progress("dense: stereo", std::size_t(n));
    ForEachImage(n, threads, [&](int i) {
      photometric[std::size_t(i)] = dense::PatchMatchView(views, i, opt);
      WriteMaps(layout, views[std::size_t(i)].name, "photometric", photometric[std::size_t(i)]);
      progress.Advance();
    });
    progress.Finish();
  }
  summary.stereo_seconds = step.Seconds();

  step.Restart();
  std::vector<dense::DepthNormal> geometric(static_cast<std::size_t>(n));
  {
    Progress progress("dense: filter", std::size_t(n));
    ForEachImage(n, threads, [&](int i) {
      geometric[std::size_t(i)] = dense::GeometricFilter(views, photometric, i, opt);
      if (!opt.plane_fill) WriteMaps(layout, views[std::size_t(i)].name, "geometric", geometric[std::size_t(i)]);
      progress.Advance();
    });
    progress.Finish();
  }
  summary.filter_seconds = step.Seconds();
  for (int i = 0; i < n; ++i) {
    summary.valid_photometric += photometric[std::size_t(i)].valid;
    summary.valid_geometric += geometric[std::size_t(i)].valid;
  }
  photometric.clear();
  photometric.shrink_to_fit();

  if (opt.plane_fill) {
    step.Restart();
    const std::vector<dense::ScenePlane> planes = dense::DetectScenePlanes(views, geometric, opt);
    summary.scene_planes = planes.size();
    std::vector<std::size_t> filled(std::size_t(n), 0);
    Progress progress("dense: planes", std::size_t(n));
    ForEachImage(n, threads, [&](int i) {
      dense::DepthNormal out;
      filled[std::size_t(i)] = dense::FillFromScenePlanes(views, geometric, planes, i, opt, out);
      WriteMaps(layout, views[std::size_t(i)].name, "geometric", out);
      progress.Advance();
    });
    progress.Finish();
    for (std::size_t f : filled) summary.plane_filled += f;
    summary.plane_seconds = step.Seconds();
  }
  // stereo_fusion fuses the images fusion.cfg lists.
  WriteFileAtomically(layout.fusion_cfg(), [&](std::ofstream& out) {
    for (const auto& v : views) out << v.name << "\n";
  }, false);
  return summary;
}

}  // namespace metricsfm
