// Scene planes for weak texture, used (the planes come from scene_planes.cpp).
// FillFromScenePlanes: an empty pixel of a uniform window whose ray meets a plane where it is
// gets that depth when (1) no source view sees through the point (a kept depth behind it: free
// space, e.g. a door opening), trying the next plane along the ray when one does, and (2) the
// window warped by the plane into at least `plane_min_views` source views where the point is not
// occluded looks the same: equal mean brightness for the uniform windows walls are made of (NCC
// for textured windows when plane_min_ncc <= 1; by default they keep PatchMatch's verdict).
#include <algorithm>
#include <cmath>

#include "mvs.hpp"

namespace metricsfm::dense {
namespace {

// Bilinear grey value; false outside the image.
bool Sample(const cv::Mat& img, float x, float y, float& out) {
  if (!(x >= 0 && y >= 0 && x < float(img.cols - 1) && y < float(img.rows - 1))) return false;
  const int x0 = int(x), y0 = int(y);
  const float ax = x - float(x0), ay = y - float(y0);
  const float* p = img.ptr<float>(y0) + x0;
  const std::size_t stride = img.step1();
  const float top = p[0] + ax * (p[1] - p[0]);
  const float bottom = p[stride] + ax * (p[stride + 1] - p[stride]);
  out = top + ay * (bottom - top);
  return true;
}

// Depth at the nearest pixel (0 = none or outside).
float NearestDepth(const DenseMap& d, float x, float y) {
  const int c = int(std::lround(x)), r = int(std::lround(y));
  if (c < 0 || r < 0 || c >= d.width || r >= d.height) return 0;
  return d.at(r, c);
}


// The fill's settings, from MvsOptions once.
struct FillParams {
  int half = 0, step = 1, nsamp = 1;  // window: (2 half + 1)^2 samples `step` pixels apart
  float free_rel = 0, cos_grazing = 0, tex = 0, max_brightness_difference = 0, min_ncc = 0;
};

FillParams FillParamsOf(const MvsOptions& opt) {
  FillParams p;
  p.half = opt.window_radius / std::max(1, opt.window_step);
  p.step = std::max(1, opt.window_step);
  p.nsamp = (2 * p.half + 1) * (2 * p.half + 1);
  p.free_rel = float(opt.plane_free_space);
  p.cos_grazing = float(std::cos(opt.plane_max_incidence_deg * M_PI / 180.0));
  p.tex = float(opt.plane_uniform_std);
  p.max_brightness_difference = float(opt.plane_max_brightness_difference);
  p.min_ncc = float(opt.plane_min_ncc);
  return p;
}

// A source view with its pose relative to the reference camera.
struct Src {
  const View* view;
  const DepthNormal* map;
  Eigen::Matrix3f R;  // ref camera -> source camera
  Eigen::Vector3f t;
};

std::vector<Src> SourcesOf(const std::vector<View>& views, const std::vector<DepthNormal>& maps, const View& ref) {
  std::vector<Src> srcs;
  for (int s : ref.sources) {
    const View& v = views[std::size_t(s)];
    const Eigen::Matrix3f R = v.R * ref.R.transpose();
    srcs.push_back({&v, &maps[std::size_t(s)], R, v.t - R * ref.t});
  }
  return srcs;
}

// The reference window around a pixel: its samples, mean and standard deviation.
struct Window {
  std::vector<float> values;
  float mean = 0, std = 0;
};

void ReadWindow(const cv::Mat& gray, int row, int col, const FillParams& p, Window& w) {
  float rsum = 0, rsum2 = 0;
  for (int dy = -p.half, k = 0; dy <= p.half; ++dy)
    for (int dx = -p.half; dx <= p.half; ++dx, ++k) {
      w.values[std::size_t(k)] = gray.at<float>(row + dy * p.step, col + dx * p.step);
      rsum += w.values[std::size_t(k)];
      rsum2 += w.values[std::size_t(k)] * w.values[std::size_t(k)];
    }
  w.mean = rsum / float(p.nsamp);
  w.std = std::sqrt(std::max(0.0f, rsum2 / float(p.nsamp) - w.mean * w.mean));
}

// The planes the ray meets within the view's depth range where they are, not too obliquely:
// (depth, plane index), nearest first.
void PlaneHits(const std::vector<ScenePlane>& planes, const View& ref, const Eigen::Vector3f& C,
               const Eigen::Vector3f& ray_w, const FillParams& p, std::vector<std::pair<float, int>>& hits) {
  hits.clear();
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const ScenePlane& pl = planes[i];
    const float denom = pl.n.dot(ray_w);
    if (std::abs(denom) < p.cos_grazing * ray_w.norm()) continue;  // seen too obliquely
    const float z = -(pl.n.dot(C) + pl.d) / denom;
    if (!(z > ref.depth_min && z < ref.depth_max)) continue;
    const Eigen::Vector3f X = C + z * ray_w;
    if (!pl.Covers(X)) continue;
    hits.emplace_back(z, int(i));
  }
  std::sort(hits.begin(), hits.end());
}

enum class SourceVerdict { kSeenThrough, kUnusable, kSame, kDifferent };

// What source `s` says about point X (reference camera frame) on the plane n_c . X + d_c = 0:
// it sees a surface behind the point (seen through), cannot judge it (behind the source,
// occluded, the warped window leaves the image), or its window warped through the plane looks
// the same as the reference's or not.
SourceVerdict JudgeInSource(const Src& s, const View& ref, const Eigen::Vector3f& X, const Eigen::Vector3f& n_c,
                            float d_c, int row, int col, const Window& rw, const FillParams& p) {
  const Eigen::Vector3f Xs = s.R * X + s.t;
  if (Xs.z() <= 0) return SourceVerdict::kUnusable;
  const Eigen::Vector3f ps = s.view->K * Xs;
  const float xs = ps.x() / ps.z(), ys = ps.y() / ps.z();
  const float ds = NearestDepth(s.map->depth, xs, ys);
  if (ds > 0 && Xs.z() < ds * (1 - p.free_rel)) return SourceVerdict::kSeenThrough;
  if (ds > 0 && Xs.z() > ds * (1 + p.free_rel)) return SourceVerdict::kUnusable;  // occluded in this source
  float ssum = 0, ssum2 = 0, cross = 0;
  for (int dy = -p.half, k = 0; dy <= p.half; ++dy)
    for (int dx = -p.half; dx <= p.half; ++dx, ++k) {
      const Eigen::Vector3f r = ref.Kinv * Eigen::Vector3f(float(col + dx * p.step), float(row + dy * p.step), 1.0f);
      const float denom = n_c.dot(r);
      if (std::abs(denom) < 1e-9f) return SourceVerdict::kUnusable;
      const Eigen::Vector3f q = s.view->K * (s.R * ((-d_c / denom) * r) + s.t);
      float val = 0;
      if (q.z() <= 0 || !Sample(s.view->gray, q.x() / q.z(), q.y() / q.z(), val)) return SourceVerdict::kUnusable;
      ssum += val;
      ssum2 += val * val;
      cross += val * rw.values[std::size_t(k)];
    }
  const float smean = ssum / float(p.nsamp);
  const float sstd = std::sqrt(std::max(0.0f, ssum2 / float(p.nsamp) - smean * smean));
  bool same = false;
  if (rw.std < p.tex && sstd < p.tex) {
    same = std::abs(smean - rw.mean) < p.max_brightness_difference;
  } else if (rw.std >= p.tex && sstd >= p.tex) {
    const float ncc = (cross / float(p.nsamp) - rw.mean * smean) / (rw.std * sstd);
    same = ncc > p.min_ncc;
  }
  return same ? SourceVerdict::kSame : SourceVerdict::kDifferent;
}

}  // namespace

std::size_t FillFromScenePlanes(const std::vector<View>& views, const std::vector<DepthNormal>& maps,
                                const std::vector<ScenePlane>& planes, int ref_index, const MvsOptions& opt,
                                DepthNormal& out) {
  const View& ref = views[std::size_t(ref_index)];
  const DepthNormal& kept = maps[std::size_t(ref_index)];
  out = kept;
  if (planes.empty()) return 0;
  const Eigen::Vector3f C = ref.Center();
  const std::vector<Src> srcs = SourcesOf(views, maps, ref);
  const FillParams p = FillParamsOf(opt);
  const int margin = p.half * p.step;
  Window rw;
  rw.values.resize(static_cast<std::size_t>(p.nsamp));
  std::vector<std::pair<float, int>> hits;
  std::size_t filled = 0;

  for (int row = margin; row < ref.height - margin; ++row)
    for (int col = margin; col < ref.width - margin; ++col) {
      if (kept.depth.at(row, col) > 0) continue;
      ReadWindow(ref.gray, row, col, p, rw);  // the same whichever plane is tried
      if (rw.std >= p.tex && opt.plane_min_ncc > 1) continue;  // textured: PatchMatch's verdict stands
      const Eigen::Vector3f ray_c = ref.Kinv * Eigen::Vector3f(float(col), float(row), 1.0f);
      PlaneHits(planes, ref, C, ref.R.transpose() * ray_c, p, hits);
      for (const auto& [z, pi] : hits) {
        const ScenePlane& pl = planes[std::size_t(pi)];
        // The plane in the reference camera's frame: n_c . X + d_c = 0.
        const Eigen::Vector3f n_c = ref.R * pl.n;
        const float d_c = pl.d - n_c.dot(ref.t);
        const Eigen::Vector3f X = z * ray_c;
        bool seen_through = false;
        int agree = 0;
        for (const Src& s : srcs) {
          const SourceVerdict v = JudgeInSource(s, ref, X, n_c, d_c, row, col, rw, p);
          if (v == SourceVerdict::kSeenThrough) {
            seen_through = true;
            break;
          }
          agree += v == SourceVerdict::kSame;
        }
        if (seen_through) continue;  // try the next plane along the ray
        if (agree >= opt.plane_min_views) {
          out.depth.at(row, col) = z;
          Eigen::Vector3f n = n_c;
          if (n.dot(ray_c) > 0) n = -n;
          for (int c = 0; c < 3; ++c) out.normal.at(row, col, c) = n(c);
          ++out.valid;
          ++filled;
        }
        break;  // the nearest plane not seen through is the one visible here
      }
    }
  return filled;
}

}  // namespace metricsfm::dense
