// The figures of an evaluation from registered clouds: floor level and offset, furniture heights
// against the reference, distance scores and the distributions eval.json plots.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "scoring.hpp"

using nlohmann::ordered_json;

namespace metricsfm::scoring {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ordered_json ParseOrNull(const std::string& text) { return text.empty() ? ordered_json(nullptr) : ordered_json::parse(text); }

std::vector<double> Histogram(const std::vector<float>& d, double bin, double max) {
  std::vector<double> counts(static_cast<std::size_t>(std::round(max / bin)), 0.0);
  for (float x : d)
    if (x < max) counts[std::min(counts.size() - 1, static_cast<std::size_t>(x / bin))] += 1;
  return counts;
}

// Share of values at or below each of steps*k, k = 1..n.
std::vector<double> Cumulative(std::vector<float> d, double step, std::size_t n) {
  std::sort(d.begin(), d.end());
  std::vector<double> out;
  for (std::size_t k = 1; k <= n; ++k) {
    const auto it = std::upper_bound(d.begin(), d.end(), static_cast<float>(step * static_cast<double>(k)));
    out.push_back(d.empty() ? 0.0 : static_cast<double>(it - d.begin()) / static_cast<double>(d.size()));
  }
  return out;
}

}  // namespace

std::string FormatFigures(const char* fmt, double a, double b, double c) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

std::vector<Eigen::Vector3f> Transformed(const std::vector<Eigen::Vector3f>& pts, const Eigen::Matrix4d& T) {
  const Eigen::Matrix3f A = T.block<3, 3>(0, 0).cast<float>();
  const Eigen::Vector3f b = T.block<3, 1>(0, 3).cast<float>();
  std::vector<Eigen::Vector3f> out(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) out[i] = A * pts[i] + b;
  return out;
}

// The lowest well-populated 1 cm level of the cloud (a floor is the largest horizontal surface in
// a room; a level with >= 30 % of the busiest level's points in the lowest 40 % of the height
// range), refined as the mean of the points within 3 cm.
double FloorLevel(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3d& up) {
  if (pts.empty()) return kNaN;
  std::vector<double> h(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) h[i] = up.dot(pts[i].cast<double>());
  std::vector<double> sorted = h;
  std::sort(sorted.begin(), sorted.end());
  const double lo = sorted[sorted.size() / 1000], hi = sorted[sorted.size() - 1 - sorted.size() / 1000];
  if (!(hi > lo)) return lo;
  const double bin = 0.01;
  const auto nbins = static_cast<std::size_t>(std::min(100000.0, std::ceil((hi - lo) / bin)) + 1);
  std::vector<std::size_t> counts(nbins, 0);
  for (double x : h)
    if (x >= lo && x <= hi) ++counts[std::min(nbins - 1, static_cast<std::size_t>((x - lo) / bin))];
  const std::size_t busiest = *std::max_element(counts.begin(), counts.end());
  std::size_t pick = 0;
  for (std::size_t i = 0; i < nbins; ++i)
    if (counts[i] >= 0.3 * static_cast<double>(busiest) && static_cast<double>(i) * bin < 0.4 * (hi - lo)) {
      pick = i;
      break;
    } else if (static_cast<double>(i) * bin >= 0.4 * (hi - lo)) {
      pick = static_cast<std::size_t>(std::max_element(counts.begin(), counts.begin() + static_cast<std::ptrdiff_t>(i)) - counts.begin());
      break;
    }
  const double level = lo + (static_cast<double>(pick) + 0.5) * bin;
  double sum = 0;
  std::size_t n = 0;
  for (double x : h)
    if (std::abs(x - level) < 0.03) {
      sum += x;
      ++n;
    }
  return n ? sum / static_cast<double>(n) : level;
}

double FloorOffset(const PointCloud& reference, double ref_floor, const Eigen::Matrix4d& S, const Eigen::Vector3d& up) {
  if (!std::isfinite(ref_floor)) return kNaN;
  const double s = S.block<3, 3>(0, 0).col(0).norm();
  const Eigen::Matrix3d Rs = S.block<3, 3>(0, 0) / s;
  std::vector<double> z;
  for (const auto& p : reference.positions) {
    if (std::abs(up.dot(p.cast<double>()) - ref_floor) > 0.03) continue;
    const Eigen::Vector3d pm = Rs.transpose() * (p.cast<double>() - S.block<3, 1>(0, 3)) / s;
    z.push_back(pm.z() * s);
  }
  if (z.empty()) return kNaN;
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

std::vector<HeightComparison> CompareHeights(const std::string& transform_text, const std::string& segments_text,
                                             const PointCloud& model, const PointCloud* reference,
                                             const Eigen::Matrix4d& S, double ref_floor, const Eigen::Vector3d& up) {
  const ordered_json transform = ParseOrNull(transform_text), segments = ParseOrNull(segments_text);
  std::vector<HeightComparison> out;
  if (!transform.is_object() || !transform.contains("evidence")) return out;
  const double scale = transform.value("scale", 1.0);
  std::map<int, Eigen::Vector3d> centroids;
  if (segments.is_object() && segments.contains("segments"))
    for (const auto& s : segments["segments"]) {
      if (!s.contains("id") || !s.contains("centroid") || s["centroid"].size() != 3) continue;
      centroids[s["id"].get<int>()] = Eigen::Vector3d(s["centroid"][0].get<double>(), s["centroid"][1].get<double>(),
                                                       s["centroid"][2].get<double>());
    }
  for (const auto& e : transform["evidence"]) {
    HeightComparison h;
    h.segment = e.value("segment", -1);
    h.cls = e.value("class", std::string());
    h.model_m = e.value("height_m", kNaN);
    if (h.cls.empty() || h.cls == "background" || e.value("weight", 0.0) <= 0) continue;
    const auto it = centroids.find(h.segment);
    if (reference && it != centroids.end() && std::isfinite(ref_floor) && std::isfinite(h.model_m)) {
      // Snap the segment's centre onto the model's points at the claimed height.
      Eigen::Vector3d c = scale * it->second;
      c.z() = h.model_m;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (const auto& p : model.positions)
        if ((p.head<2>().cast<double>() - c.head<2>()).norm() < 0.3 && std::abs(p.z() - c.z()) < 0.03) {
          sum += p.cast<double>();
          ++n;
        }
      if (n >= 5) c = sum / n;
      const Eigen::Vector3d q = S.block<3, 3>(0, 0) * c + S.block<3, 1>(0, 3);
      const double hq = up.dot(q);
      std::vector<double> hs;
      for (std::size_t i = 0; i < reference->size(); ++i) {
        const Eigen::Vector3d p = reference->positions[i].cast<double>();
        const double hp = up.dot(p);
        if (std::abs(hp - hq) > 0.15) continue;
        if (((p - hp * up) - (q - hq * up)).norm() > 0.2) continue;
        if (reference->has_normals() && std::abs(up.dot(reference->normals[i].cast<double>())) < 0.9) continue;
        hs.push_back(hp);
      }
      if (hs.size() >= 5) {
        std::nth_element(hs.begin(), hs.begin() + static_cast<std::ptrdiff_t>(hs.size() / 2), hs.end());
        h.reference_m = hs[hs.size() / 2] - ref_floor;
      }
    }
    out.push_back(h);
  }
  return out;
}

std::vector<ThresholdScore> ThresholdScores(const std::vector<float>& d_mr, const std::vector<float>& d_rm,
                                            const std::vector<double>& thresholds_m) {
  std::vector<ThresholdScore> out;
  for (double t : thresholds_m) {
    ThresholdScore s;
    s.threshold_m = t;
    s.accuracy = static_cast<double>(std::count_if(d_mr.begin(), d_mr.end(), [&](float d) { return d <= t; })) / static_cast<double>(d_mr.size());
    s.completeness = static_cast<double>(std::count_if(d_rm.begin(), d_rm.end(), [&](float d) { return d <= t; })) / static_cast<double>(d_rm.size());
    s.f1 = s.accuracy + s.completeness > 0 ? 2 * s.accuracy * s.completeness / (s.accuracy + s.completeness) : 0;
    out.push_back(s);
  }
  return out;
}

void DistancePlots(const std::vector<float>& d_mr, const std::vector<float>& d_rm, EvalPlots& plots) {
  plots.histogram_model_to_reference = Histogram(d_mr, plots.distance_bin_m, plots.distance_max_m);
  plots.histogram_reference_to_model = Histogram(d_rm, plots.distance_bin_m, plots.distance_max_m);
  plots.cumulative_accuracy = Cumulative(d_mr, plots.cumulative_step_m, plots.cumulative_steps);
  plots.cumulative_completeness = Cumulative(d_rm, plots.cumulative_step_m, plots.cumulative_steps);
}

void HeightPlot(const PointCloud& model, const std::string& transform_text, EvalPlots& plots) {
  const double bin = plots.height_bin_m, max = plots.height_max_m;
  std::vector<double> counts(static_cast<std::size_t>(max / bin), 0.0);
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (model.has_normals() && std::abs(model.normals[i].z()) < 0.9) continue;
    const double z = model.positions[i].z();
    if (z >= 0 && z < max) counts[static_cast<std::size_t>(z / bin)] += 1;
  }
  plots.height_counts = std::move(counts);
  const ordered_json transform = ParseOrNull(transform_text);
  if (transform.is_object() && transform.contains("evidence"))
    for (const auto& e : transform["evidence"])
      if (e.value("weight", 0.0) > 0)
        plots.height_classes.push_back({e.value("class", ""), e.value("height_m", 0.0), e.value("prior_mean_m", 0.0)});
}

}  // namespace metricsfm::scoring
