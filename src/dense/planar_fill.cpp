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

}  // namespace

std::size_t FillFromScenePlanes(const std::vector<View>& views, const std::vector<DepthNormal>& maps,
                                const std::vector<ScenePlane>& planes, int ref_index, const MvsOptions& opt,
                                DepthNormal& out) {
  const View& ref = views[std::size_t(ref_index)];
  const DepthNormal& kept = maps[std::size_t(ref_index)];
  out = kept;
  if (planes.empty()) return 0;
  const Eigen::Vector3f C = ref.Center();
  struct Src {
    const View* view;
    const DepthNormal* map;
    Eigen::Matrix3f R;  // ref camera -> source camera
    Eigen::Vector3f t;
  };
  std::vector<Src> srcs;
  for (int s : ref.sources) {
    const View& v = views[std::size_t(s)];
    const Eigen::Matrix3f R = v.R * ref.R.transpose();
    srcs.push_back({&v, &maps[std::size_t(s)], R, v.t - R * ref.t});
  }
  const int half = opt.window_radius / std::max(1, opt.window_step);
  const int step = std::max(1, opt.window_step);
  const int margin = half * step;
  const float free_rel = float(opt.plane_free_space);
  const float cos_grazing = float(std::cos(opt.plane_max_incidence_deg * M_PI / 180.0));
  const int nsamp = (2 * half + 1) * (2 * half + 1);
  const float tex = float(opt.plane_uniform_std);
  std::vector<float> rv(static_cast<std::size_t>(nsamp));
  std::vector<std::pair<float, int>> hits;
  std::size_t filled = 0;

  for (int row = margin; row < ref.height - margin; ++row)
    for (int col = margin; col < ref.width - margin; ++col) {
      if (kept.depth.at(row, col) > 0) continue;
      // Reference window, the same whichever plane is tried.
      float rsum = 0, rsum2 = 0;
      for (int dy = -half, k = 0; dy <= half; ++dy)
        for (int dx = -half; dx <= half; ++dx, ++k) {
          rv[std::size_t(k)] = ref.gray.at<float>(row + dy * step, col + dx * step);
          rsum += rv[std::size_t(k)];
          rsum2 += rv[std::size_t(k)] * rv[std::size_t(k)];
        }
      const float rmean = rsum / float(nsamp);
      const float rstd = std::sqrt(std::max(0.0f, rsum2 / float(nsamp) - rmean * rmean));
      if (rstd >= tex && opt.plane_min_ncc > 1) continue;  // textured: PatchMatch's verdict stands
      const Eigen::Vector3f ray_c = ref.Kinv * Eigen::Vector3f(float(col), float(row), 1.0f);
      const Eigen::Vector3f ray_w = ref.R.transpose() * ray_c;
      hits.clear();
      for (std::size_t p = 0; p < planes.size(); ++p) {
        const ScenePlane& pl = planes[p];
        const float denom = pl.n.dot(ray_w);
        if (std::abs(denom) < cos_grazing * ray_w.norm()) continue;  // seen too obliquely
        const float z = -(pl.n.dot(C) + pl.d) / denom;
        if (!(z > ref.depth_min && z < ref.depth_max)) continue;
        const Eigen::Vector3f X = C + z * ray_w;
        if (!pl.Covers(X)) continue;
        hits.emplace_back(z, int(p));
      }
      std::sort(hits.begin(), hits.end());
      for (const auto& [z, p] : hits) {
        const ScenePlane& pl = planes[std::size_t(p)];
        // The plane in the reference camera's frame: n_c . X + d_c = 0.
        const Eigen::Vector3f n_c = ref.R * pl.n;
        const float d_c = pl.d - n_c.dot(ref.t);
        const Eigen::Vector3f X = z * ray_c;
        bool seen_through = false;
        int agree = 0;
        for (const Src& s : srcs) {
          const Eigen::Vector3f Xs = s.R * X + s.t;
          if (Xs.z() <= 0) continue;
          const Eigen::Vector3f ps = s.view->K * Xs;
          const float xs = ps.x() / ps.z(), ys = ps.y() / ps.z();
          const float ds = NearestDepth(s.map->depth, xs, ys);
          if (ds > 0 && Xs.z() < ds * (1 - free_rel)) {
            seen_through = true;  // the source sees a surface behind the point
            break;
          }
          if (ds > 0 && Xs.z() > ds * (1 + free_rel)) continue;  // occluded in this source
          // The window warped into the source through the plane.
          float ssum = 0, ssum2 = 0, cross = 0;
          bool inside = true;
          for (int dy = -half, k = 0; dy <= half && inside; ++dy)
            for (int dx = -half; dx <= half; ++dx, ++k) {
              const Eigen::Vector3f r = ref.Kinv * Eigen::Vector3f(float(col + dx * step), float(row + dy * step), 1.0f);
              const float denom = n_c.dot(r);
              if (std::abs(denom) < 1e-9f) {
                inside = false;
                break;
              }
              const Eigen::Vector3f q = s.view->K * (s.R * ((-d_c / denom) * r) + s.t);
              float val = 0;
              if (q.z() <= 0 || !Sample(s.view->gray, q.x() / q.z(), q.y() / q.z(), val)) {
                inside = false;
                break;
              }
              ssum += val;
              ssum2 += val * val;
              cross += val * rv[std::size_t(k)];
            }
          if (!inside) continue;
          const float smean = ssum / float(nsamp);
          const float sstd = std::sqrt(std::max(0.0f, ssum2 / float(nsamp) - smean * smean));
          bool same = false;
          if (rstd < tex && sstd < tex) {
            same = std::abs(smean - rmean) < float(opt.plane_max_brightness_difference);
          } else if (rstd >= tex && sstd >= tex) {
            const float ncc = (cross / float(nsamp) - rmean * smean) / (rstd * sstd);
            same = ncc > float(opt.plane_min_ncc);
          }
          agree += same;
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
