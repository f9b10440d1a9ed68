// Our matcher: exact nearest neighbours from one matrix product per pair (unit descriptors:
// squared distance = 2 - 2 a.b), which gives both directions at once, so the ratio test and the
// mutual check cost a single GEMM; then RANSAC on the fundamental matrix and, where the focal
// length is known, the essential matrix, as COLMAP's geometric verification does.
#include "metricsfm/sfm/matching.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <numeric>
#include <set>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <Eigen/Core>
#include <thread>

#include "metricsfm/error.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/sfm/descriptor_dots.hpp"
#include "metricsfm/threads.hpp"

namespace metricsfm {

std::vector<std::pair<std::uint32_t, std::uint32_t>> ExhaustivePairs(const std::vector<std::uint32_t>& ids) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t i = 0; i < ids.size(); ++i)
    for (std::size_t j = i + 1; j < ids.size(); ++j) pairs.emplace_back(ids[i], ids[j]);
  return pairs;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> SequentialPairs(const std::vector<std::uint32_t>& ids, int overlap,
                                                                     bool quadratic) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  const std::size_t n = ids.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 1; k <= overlap && i + static_cast<std::size_t>(k) < n; ++k) pairs.emplace_back(ids[i], ids[i + static_cast<std::size_t>(k)]);
    if (quadratic)
      for (std::size_t step = 2 * static_cast<std::size_t>(overlap); i + step < n; step *= 2) pairs.emplace_back(ids[i], ids[i + step]);
  }
  return pairs;
}

namespace {

struct ImageFeatures {
  DescriptorRows descriptors;  // unit rows
  std::vector<cv::Point2f> points;  // COLMAP pixel convention
  std::uint32_t camera_id = 0;
};

// Best and second-best similarity of each row and of each column of A * B^T, computed in row
// blocks so that memory stays bounded for large feature counts.
struct Neighbours {
  std::vector<int> best;
  std::vector<float> s1, s2;  // best and second-best similarity
  explicit Neighbours(Eigen::Index n) : best(static_cast<std::size_t>(n), -1), s1(static_cast<std::size_t>(n), -2.f), s2(static_cast<std::size_t>(n), -2.f) {}
  void Offer(Eigen::Index i, int j, float s) {
    const auto k = static_cast<std::size_t>(i);
    if (s > s1[k]) {
      s2[k] = s1[k];
      s1[k] = s;
      best[k] = j;
    } else if (s > s2[k]) {
      s2[k] = s;
    }
  }
  // Index of the ratio-test winner for row i, or -1. Distances from unit-vector similarity.
  int Accept(std::size_t i, double max_ratio) const {
    if (best[i] < 0) return -1;
    const double d1 = std::sqrt(std::max(0.0, 2.0 - 2.0 * s1[i])), d2 = std::sqrt(std::max(0.0, 2.0 - 2.0 * s2[i]));
    return d1 < max_ratio * d2 ? best[i] : -1;
  }
};

void NearestNeighbours(const ImageFeatures& a, const ImageFeatures& b, Neighbours& ab, Neighbours& ba) {
  constexpr Eigen::Index kBlock = 1024;
  const auto nb = static_cast<std::size_t>(b.descriptors.rows());
  std::vector<float> S;
  for (Eigen::Index r0 = 0; r0 < a.descriptors.rows(); r0 += kBlock) {
    const Eigen::Index rows = std::min(kBlock, a.descriptors.rows() - r0);
    S.resize(static_cast<std::size_t>(rows) * nb);
    DescriptorDots(a.descriptors.row(r0).data(), static_cast<std::size_t>(rows), b.descriptors.data(), nb, S.data());
    for (Eigen::Index i = 0; i < rows; ++i) {
      const float* row = S.data() + static_cast<std::size_t>(i) * nb;
      for (std::size_t j = 0; j < nb; ++j) {
        ab.Offer(r0 + i, static_cast<int>(j), row[j]);
        ba.Offer(static_cast<Eigen::Index>(j), static_cast<int>(r0 + i), row[j]);
      }
    }
  }
}

struct PairResult {
  FeatureMatches raw;
  TwoViewGeometry geometry;
  bool verified = false;
};

PairResult MatchPair(const ImageFeatures& a, const ImageFeatures& b, const DatabaseCamera* ca, const DatabaseCamera* cb,
                     const MatchOptions& opt) {
  PairResult r;
  if (a.descriptors.rows() < 2 || b.descriptors.rows() < 2) return r;
  Neighbours ab(a.descriptors.rows()), ba(b.descriptors.rows());
  NearestNeighbours(a, b, ab, ba);
  for (std::size_t i = 0; i < ab.best.size(); ++i) {
    const int j = ab.Accept(i, opt.max_ratio);
    if (j < 0) continue;
    if (opt.cross_check && ba.Accept(static_cast<std::size_t>(j), opt.max_ratio) != static_cast<int>(i)) continue;
    r.raw.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
  }
  if (static_cast<int>(r.raw.size()) < opt.min_inliers) return r;

  std::vector<cv::Point2f> p1, p2;
  for (const auto& m : r.raw) {
    p1.push_back(a.points[m[0]]);
    p2.push_back(b.points[m[1]]);
  }
  std::vector<uchar> mask_f;
  const cv::Mat F = cv::findFundamentalMat(p1, p2, cv::USAC_FM_8PTS, opt.max_error_px, opt.confidence, mask_f);
  if (F.rows != 3 || F.cols != 3) return r;
  std::vector<uchar> mask = mask_f;
  TwoViewConfig config = TwoViewConfig::kUncalibrated;
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  // Essential matrix with the focal priors, in normalised coordinates, when both are known.
  if (ca && cb && ca->prior_focal_length && cb->prior_focal_length) {
    std::vector<cv::Point2f> n1, n2;
    auto normalise = [](const Camera& c, const cv::Point2f& p) {
      const Eigen::Vector3d ray = c.Unproject({p.x, p.y});
      return cv::Point2f(static_cast<float>(ray.x()), static_cast<float>(ray.y()));
    };
    for (std::size_t k = 0; k < p1.size(); ++k) {
      n1.push_back(normalise(ca->camera, p1[k]));
      n2.push_back(normalise(cb->camera, p2[k]));
    }
    const double f = 0.5 * (ca->camera.MeanFocalLength() + cb->camera.MeanFocalLength());
    std::vector<uchar> mask_e;
    const cv::Mat Em = cv::findEssentialMat(n1, n2, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC, opt.confidence,
                                            opt.max_error_px / f, mask_e);
    if (Em.rows == 3 && Em.cols == 3) {
      const int ne = cv::countNonZero(mask_e), nf = cv::countNonZero(mask_f);
      // As COLMAP: calibrated when the essential matrix explains nearly as much as F.
      if (ne >= 0.95 * nf) {
        config = TwoViewConfig::kCalibrated;
        mask = mask_e;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) E(i, j) = Em.at<double>(i, j);
      }
    }
  }
  for (std::size_t k = 0; k < mask.size(); ++k)
    if (mask[k]) r.geometry.inlier_matches.push_back(r.raw[k]);
  const auto inliers = static_cast<int>(r.geometry.inlier_matches.size());
  if (inliers < opt.min_inliers || inliers < opt.min_inlier_ratio * static_cast<double>(r.raw.size())) {
    r.geometry.inlier_matches.clear();
    return r;
  }
  r.geometry.config = config;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.geometry.F(i, j) = F.at<double>(i, j);
  r.geometry.E = E;
  r.verified = true;
  return r;
}

ImageFeatures ReadFeatures(const Database& db, std::uint32_t id, std::uint32_t camera_id) {
  ImageFeatures f;
  const Keypoints k = db.ReadKeypoints(id);
  const Descriptors d = db.ReadDescriptors(id);
  if (k.size() != d.size())
    throw Error(ErrorKind::kBadInput, db.path().string() + ": image " + std::to_string(id) + " has " +
                                          std::to_string(k.size()) + " keypoints but " + std::to_string(d.size()) + " descriptors");
  for (std::size_t n = 0; n < k.size(); ++n)
    f.points.emplace_back(k.data[n * static_cast<std::size_t>(k.cols)], k.data[n * static_cast<std::size_t>(k.cols) + 1]);
  if (d.cols != 128) throw Error(ErrorKind::kBadInput, db.path().string() + ": descriptors of image " + std::to_string(id) + " are not 128-dimensional");
  f.descriptors = UnitDescriptors(d);
  f.camera_id = camera_id;
  return f;
}

// The pairs in groups that each touch at most `held` images: ordered by tiles of held / 2 images
// (the smaller id's tile, then the larger's), so that a group is one tile against another and
// every image is read about (images / tile) times however many pairs it is in.
std::vector<std::vector<std::size_t>> PairGroups(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs, std::size_t held) {
  std::map<std::uint32_t, std::size_t> place;
  for (const auto& [i, j] : pairs) place.emplace(i, 0), place.emplace(j, 0);
  std::size_t n = 0;
  for (auto& [id, at] : place) at = n++;
  const std::size_t tile = std::max<std::size_t>(1, held / 2);
  std::vector<std::size_t> order(pairs.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](std::size_t k) {
    const std::size_t a = place[pairs[k].first] / tile, b = place[pairs[k].second] / tile;
    return std::make_pair(std::min(a, b), std::max(a, b));
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return key(x) < key(y); });
  std::vector<std::vector<std::size_t>> groups;
  std::set<std::uint32_t> touched;
  for (std::size_t k : order) {
    const std::size_t more = (touched.count(pairs[k].first) ? 0 : 1) + (touched.count(pairs[k].second) ? 0 : 1);
    if (groups.empty() || touched.size() + more > std::max<std::size_t>(2, held)) {
      groups.emplace_back();
      touched.clear();
    }
    groups.back().push_back(k);
    touched.insert(pairs[k].first);
    touched.insert(pairs[k].second);
  }
  return groups;
}

}  // namespace

MatchStats MatchAndVerify(Database& db, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs,
                          const MatchOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  MatchStats stats;
  std::map<std::uint32_t, DatabaseCamera> cameras;
  for (const auto& c : db.ReadCameras()) cameras[c.camera.camera_id] = c;
  std::map<std::uint32_t, std::uint32_t> camera_of;
  for (const auto& im : db.ReadImages()) camera_of[im.image_id] = im.camera_id;

  Progress progress("matching", pairs.size());
  const int threads = EffectiveThreads(opt.threads);
  const int saved = cv::getNumThreads();
  cv::setNumThreads(1);
  std::map<std::uint32_t, ImageFeatures> features;  // the current group's images
  for (const std::vector<std::size_t>& group : PairGroups(pairs, static_cast<std::size_t>(opt.max_images_held))) {
    std::set<std::uint32_t> needed;
    for (std::size_t k : group) needed.insert(pairs[k].first), needed.insert(pairs[k].second);
    for (auto it = features.begin(); it != features.end();) it = needed.count(it->first) ? std::next(it) : features.erase(it);
    for (std::uint32_t id : needed)
      if (!features.count(id)) {
        features.emplace(id, ReadFeatures(db, id, camera_of.count(id) ? camera_of[id] : 0));
        ++stats.images_read;
      }
    stats.most_images_held = std::max(stats.most_images_held, features.size());

    std::vector<PairResult> results(group.size());
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t g; (g = next++) < group.size();) {
        const auto& a = features.at(pairs[group[g]].first);
        const auto& b = features.at(pairs[group[g]].second);
        const auto ca = cameras.find(a.camera_id), cb = cameras.find(b.camera_id);
        // The essential matrix's RANSAC draws from this thread's generator: seeded by the pair, so
        // that a pair's result does not depend on which thread matched it, or after which pairs.
        cv::theRNG().state = 0x9e3779b97f4a7c15ull ^ ((std::uint64_t{pairs[group[g]].first} << 32) | pairs[group[g]].second);
        results[g] = MatchPair(a, b, ca == cameras.end() ? nullptr : &ca->second, cb == cameras.end() ? nullptr : &cb->second, opt);
        progress.Advance();
      }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();

    db.BeginTransaction();
    for (std::size_t g = 0; g < group.size(); ++g) {
      const auto& [i, j] = pairs[group[g]];
      const PairResult& r = results[g];
      db.WriteMatches(i, j, r.raw);
      stats.raw_matches += r.raw.size();
      TwoViewGeometry geometry = r.geometry;
      if (!r.verified) geometry.config = TwoViewConfig::kUndefined;  // COLMAP also records failed pairs
      db.WriteTwoViewGeometry(i, j, geometry);
      if (r.verified) {
        ++stats.verified;
        stats.inlier_matches += r.geometry.inlier_matches.size();
      }
    }
    db.Commit();
  }
  cv::setNumThreads(saved);
  progress.Finish();
  stats.pairs = pairs.size();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace metricsfm

namespace metricsfm {

void MatchOptions::Check() const {
  CheckRange("MatchOptions.max_ratio", max_ratio, 0.0, 1.0);
  CheckPositive("MatchOptions.max_error_px", max_error_px);
  CheckRange("MatchOptions.confidence", confidence, 0.0, 1.0);
  CheckRange("MatchOptions.min_inliers", min_inliers, 5, 100000);
  CheckRange("MatchOptions.min_inlier_ratio", min_inlier_ratio, 0.0, 1.0);
  CheckRange("MatchOptions.max_images_held", max_images_held, 2, 1 << 30);
  CheckThreads("--threads", threads);
}

OptionList MatchOptions::ToList() const {
  OptionList l;
  l.Add("max_ratio", max_ratio).Add("cross_check", cross_check).Add("max_error_px", max_error_px);
  l.Add("confidence", confidence).Add("min_inliers", min_inliers).Add("min_inlier_ratio", min_inlier_ratio);
  return l;
}

}  // namespace metricsfm
