#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <thread>

#include "metricsfm/error.hpp"
#include "metricsfm/features.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/threads.hpp"

namespace metricsfm {

void ExtractSift(const std::filesystem::path& path, const FeatureOptions& opt, Keypoints& keypoints,
                 Descriptors& descriptors) {
  // Stored pixel layout, as COLMAP reads it (EXIF orientation is not applied).
  cv::Mat gray = cv::imread(path.string(), cv::IMREAD_GRAYSCALE | cv::IMREAD_IGNORE_ORIENTATION);
  if (gray.empty()) ThrowBadInput(path.string(), "", "cannot decode the image");
  double scale = 1.0;
  const int long_side = std::max(gray.cols, gray.rows);
  if (opt.max_image_size > 0 && long_side > opt.max_image_size) {
    scale = static_cast<double>(opt.max_image_size) / long_side;
    cv::resize(gray, gray, cv::Size(), scale, scale, cv::INTER_AREA);
  }
  auto sift = cv::SIFT::create(opt.max_features, 3, opt.contrast_threshold);
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  sift->detectAndCompute(gray, cv::noArray(), kps, desc);

  const double inv = 1.0 / scale;
  keypoints.cols = 4;
  keypoints.data.clear();
  keypoints.data.reserve(kps.size() * 4);
  descriptors.cols = 128;
  descriptors.data.assign(kps.size() * 128, 0);
  for (std::size_t i = 0; i < kps.size(); ++i) {
    // OpenCV's pixel centres are at integers, COLMAP's at +0.5. OpenCV 4.6's SIFT also reports
    // positions 0.25 px too large: it doubles the image with centre-aligned interpolation but
    // halves coordinates as if corner-aligned (measured on symmetric blobs: +0.248 px). Both
    // are corrected here, then scaled back to full resolution.
    constexpr double kToColmap = 0.5 - 0.25;
    keypoints.data.push_back(static_cast<float>((kps[i].pt.x + kToColmap) * inv));
    keypoints.data.push_back(static_cast<float>((kps[i].pt.y + kToColmap) * inv));
    keypoints.data.push_back(static_cast<float>(kps[i].size / 2.0 * inv));
    keypoints.data.push_back(static_cast<float>(kps[i].angle * CV_PI / 180.0));
    const float* row = desc.ptr<float>(static_cast<int>(i));
    float v[128];
    double norm = 0;
    if (opt.root_sift) {
      for (int j = 0; j < 128; ++j) norm += std::abs(row[j]);
      for (int j = 0; j < 128; ++j) v[j] = static_cast<float>(std::sqrt(std::abs(row[j]) / std::max(norm, 1e-12)));
    } else {
      for (int j = 0; j < 128; ++j) norm += static_cast<double>(row[j]) * row[j];
      norm = std::sqrt(norm);
      for (int j = 0; j < 128; ++j) v[j] = static_cast<float>(row[j] / std::max(norm, 1e-12));
    }
    // Unit vectors scaled by 512 into bytes, as COLMAP stores SIFT descriptors.
    for (int j = 0; j < 128; ++j)
      descriptors.data[i * 128 + static_cast<std::size_t>(j)] =
          static_cast<std::uint8_t>(std::min(255.0f, std::round(512.0f * v[j])));
  }
}

FeatureStats ExtractFeatures(const std::vector<FeatureJob>& jobs, Database& db, const FeatureOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  const int threads = std::max(1, std::min<int>(static_cast<int>(jobs.size()),
                                                EffectiveThreads(opt.threads)));
  struct Result {
    Keypoints k;
    Descriptors d;
    std::optional<Error> error;
    bool done = false;
  };
  std::vector<Result> results(jobs.size());
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::condition_variable ready;
  const int saved_threads = cv::getNumThreads();
  cv::setNumThreads(1);  // parallel over images, not inside OpenCV
  auto worker = [&] {
    for (std::size_t i; (i = next++) < jobs.size();) {
      Result r;
      try {
        ExtractSift(jobs[i].path, opt, r.k, r.d);
      } catch (const Error& e) {
        r.error = e;
      }
      std::lock_guard<std::mutex> lock(mutex);
      r.done = true;
      results[i] = std::move(r);
      ready.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);

  FeatureStats stats;
  Progress progress("features", jobs.size());
  std::optional<Error> failure;
  db.BeginTransaction();
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    Result r;
    {
      std::unique_lock<std::mutex> lock(mutex);
      ready.wait(lock, [&] { return results[i].done; });
      r = std::move(results[i]);
    }
    if (r.error) {
      failure = r.error;
      next = jobs.size();  // stop handing out work
      break;
    }
    db.WriteKeypoints(jobs[i].image_id, r.k);
    db.WriteDescriptors(jobs[i].image_id, r.d);
    stats.keypoints += r.k.size();
    ++stats.images;
    progress.Advance();
  }
  for (auto& t : pool) t.join();
  cv::setNumThreads(saved_threads);
  if (failure) {
    db.Rollback();  // the database keeps its earlier state
    throw *failure;
  }
  db.Commit();
  progress.Finish();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace metricsfm

namespace metricsfm {

void FeatureOptions::Check() const {
  CheckRange("--max-features", max_features, 100, 100000);
  CheckRange("FeatureOptions.max_image_size", max_image_size, 100, 100000);
  CheckRange("--sift-contrast", contrast_threshold, 0.001, 0.2);
  CheckThreads("--threads", threads);
}

OptionList FeatureOptions::ToList() const {
  OptionList l;
  l.Add("max_features", max_features).Add("max_image_size", max_image_size).Add("root_sift", root_sift);
  l.Add("contrast_threshold", contrast_threshold);
  return l;
}

}  // namespace metricsfm
