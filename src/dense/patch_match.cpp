// PatchMatch stereo for one reference view (our own design after Bleyer et al. 2011 and the
// red-black scheme of Galliani et al. 2015): every pixel holds a slanted plane (depth, normal);
// planes start random, spread to neighbours and are refined by shrinking random perturbations.
// The cost of a plane is 1 - NCC of a sparse window warped into each source view by the plane's
// homography, averaged over the best few source views (occlusions spoil the others).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "mvs.hpp"
#include "window_ncc.hpp"

namespace metricsfm::dense {
namespace {

constexpr int kMaxSources = 16;

// Small fast generator (xorshift64*); seeded per image so results do not depend on threads.
struct Rng {
  std::uint64_t s;
  explicit Rng(std::uint64_t seed) : s(seed * 0x9E3779B97F4A7C15ull + 0x1234567ull) {}
  std::uint64_t Next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ull;
  }
  float Uniform() { return float(Next() >> 40) * (1.0f / 16777216.0f); }  // [0, 1)
  float Symmetric() { return 2.0f * Uniform() - 1.0f; }                     // [-1, 1)
};

struct Source {
  float A[9];  // K_s R_rel K_ref^-1, row-major
  float b[3];  // K_s t_rel
};

class PlaneCost {
 public:
  PlaneCost(const std::vector<View>& views, int ref, const MvsOptions& opt) : ref_(views[std::size_t(ref)]) {
    const View& r = ref_;
    for (int s : r.sources) {
      if (int(sources_.size()) >= kMaxSources) break;
      const View& v = views[std::size_t(s)];
      const Eigen::Matrix3f Rrel = v.R * r.R.transpose();
      const Eigen::Vector3f trel = v.t - Rrel * r.t;
      const Eigen::Matrix3f A = v.K * Rrel * r.Kinv;
      const Eigen::Vector3f b = v.K * trel;
      Source src{};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) src.A[i * 3 + j] = A(i, j);
      for (int i = 0; i < 3; ++i) src.b[i] = b(i);
      images_[sources_.size()] = {v.gray.ptr<float>(0), int(v.gray.step1()), v.width, v.height};
      sources_.push_back(src);
    }
    best_ = std::clamp(opt.best_sources, 1, std::max(1, int(sources_.size())));
    int step = std::max(1, opt.window_step), side = 2 * (opt.window_radius / step) + 1;
    if (side * side > kMaxWindowSamples) {  // keep the sample count bounded whatever the options say
      side = 11;
      step = std::max(1, (2 * opt.window_radius) / 10);
    }
    grid_ = SampleGrid(side, step);
    fx_inv_ = r.Kinv(0, 0);
    fy_inv_ = r.Kinv(1, 1);
    cx_ = r.K(0, 2);
    cy_ = r.K(1, 2);
  }

  bool HasSources() const { return !sources_.empty(); }
  int margin() const { return (grid_.side / 2) * grid_.step; }
  int samples() const { return grid_.n; }

  Eigen::Vector3f Ray(float u, float v) const { return {(u - cx_) * fx_inv_, (v - cy_) * fy_inv_, 1.0f}; }

  // Zero-mean, unit-norm window of the reference around (u, v); returns its standard deviation.
  float Reference(int u, int v, float* rhat) const {
    const float* img = ref_.gray.ptr<float>(0);
    const int stride = int(ref_.gray.step1());
    const int half = grid_.side / 2, step = grid_.step, n = grid_.n;
    float sum = 0;
    int k = 0;
    for (int dy = -half; dy <= half; ++dy)
      for (int dx = -half; dx <= half; ++dx) {
        const float val = img[(v + dy * step) * stride + (u + dx * step)];
        rhat[k++] = val;
        sum += val;
      }
    const float mean = sum / float(n);
    float ss = 0;
    for (int i = 0; i < n; ++i) {
      rhat[i] -= mean;
      ss += rhat[i] * rhat[i];
    }
    const float norm = std::sqrt(ss);
    if (norm > 0)
      for (int i = 0; i < n; ++i) rhat[i] /= norm;
    return std::sqrt(ss / float(n));
  }

  // Cost of the plane through depth d along pixel (u, v)'s ray with camera-frame normal n.
  float Cost(int u, int v, const float* rhat, float d, const Eigen::Vector3f& n) const {
    const Eigen::Vector3f ray = Ray(float(u), float(v));
    const float c = d * n.dot(ray);  // n . X0 with X0 = d * ray
    if (!(c < -1e-6f)) return kMaxWindowCost;
    // H = A + b m^T with m = K_ref^-T n / c.
    const float m0 = n.x() * fx_inv_ / c, m1 = n.y() * fy_inv_ / c;
    const float m2 = (n.z() - n.x() * cx_ * fx_inv_ - n.y() * cy_ * fy_inv_) / c;
    const int ns = int(sources_.size());
    float H[kMaxSources][9];
    for (int s = 0; s < ns; ++s) {
      const Source& src = sources_[std::size_t(s)];
      for (int i = 0; i < 3; ++i) {
        H[s][i * 3 + 0] = src.A[i * 3 + 0] + src.b[i] * m0;
        H[s][i * 3 + 1] = src.A[i * 3 + 1] + src.b[i] * m1;
        H[s][i * 3 + 2] = src.A[i * 3 + 2] + src.b[i] * m2;
      }
    }
    const float first = float(margin());  // the window's first sample is up and left of (u, v) by this
    float costs[kMaxSources];
    WarpedWindowCosts(H, ns, float(u) - first, float(v) - first, grid_, rhat, images_, costs);
    // Mean of the best_ costs (partial selection sort: ns is small).
    float total = 0;
    for (int i = 0; i < best_; ++i) {
      int arg = i;
      for (int j = i + 1; j < ns; ++j)
        if (costs[j] < costs[arg]) arg = j;
      std::swap(costs[i], costs[arg]);
      total += costs[i];
    }
    return total / float(best_);
  }

 private:
  const View& ref_;
  std::vector<Source> sources_;
  SourceImage images_[kMaxSources];
  int best_ = 1;
  SampleGrid grid_{7, 1};
  float fx_inv_ = 1, fy_inv_ = 1, cx_ = 0, cy_ = 0;
};

// A unit normal facing the camera (n . ray < 0), leaning away from fronto-parallel by up to
// `spread` (1 = anywhere in the hemisphere).
Eigen::Vector3f RandomNormal(Rng& rng, const Eigen::Vector3f& ray_unit, float spread) {
  Eigen::Vector3f r;
  do {
    r = {rng.Symmetric(), rng.Symmetric(), rng.Symmetric()};
  } while (r.squaredNorm() > 1 || r.squaredNorm() < 1e-6f);
  Eigen::Vector3f n = (-ray_unit + spread * r.normalized()).normalized();
  if (n.dot(ray_unit) > -0.05f) n = (n - (n.dot(ray_unit) + 0.05f) * ray_unit).normalized();
  return n;
}

Eigen::Vector3f PerturbNormal(Rng& rng, const Eigen::Vector3f& n, const Eigen::Vector3f& ray_unit, float amount) {
  Eigen::Vector3f p = (n + amount * Eigen::Vector3f(rng.Symmetric(), rng.Symmetric(), rng.Symmetric())).normalized();
  if (p.dot(ray_unit) > -0.05f) return n;
  return p;
}

}  // namespace

DepthNormal PatchMatchView(const std::vector<View>& views, int ref_index, const MvsOptions& opt) {
  const View& ref = views[std::size_t(ref_index)];
  const int W = ref.width, H = ref.height;
  DepthNormal out{DenseMap(W, H, 1), DenseMap(W, H, 3), DenseMap(W, H, 1), 0};
  const PlaneCost cost(views, ref_index, opt);
  if (!cost.HasSources() || !(ref.depth_max > ref.depth_min) || ref.depth_min <= 0) return out;
  const int margin = cost.margin();
  if (W <= 2 * margin + 2 || H <= 2 * margin + 2) return out;

  Rng rng(opt.seed * 1000003ull + std::uint64_t(ref_index));
  const std::size_t npix = std::size_t(W) * H;
  std::vector<float> depth(npix, 0), best(npix, kMaxWindowCost);
  std::vector<Eigen::Vector3f> normal(npix, Eigen::Vector3f(0, 0, -1));
  std::vector<std::uint8_t> textured(npix, 0);
  std::vector<float> rhat_all;  // reference windows, computed once per pixel
  const int nsamp = cost.samples();
  rhat_all.assign(npix * std::size_t(nsamp), 0.0f);
  const float inv_lo = 1.0f / ref.depth_max, inv_hi = 1.0f / ref.depth_min;
  auto random_depth = [&] { return 1.0f / (inv_lo + rng.Uniform() * (inv_hi - inv_lo)); };

  // Initialisation: random planes.
  for (int v = margin; v < H - margin; ++v)
    for (int u = margin; u < W - margin; ++u) {
      const std::size_t i = std::size_t(v) * W + u;
      float* rhat = &rhat_all[i * std::size_t(nsamp)];
      if (cost.Reference(u, v, rhat) < opt.min_texture) continue;
      textured[i] = 1;
      const Eigen::Vector3f ray_unit = cost.Ray(float(u), float(v)).normalized();
      depth[i] = random_depth();
      normal[i] = RandomNormal(rng, ray_unit, 0.8f);
      best[i] = cost.Cost(u, v, rhat, depth[i], normal[i]);
    }

  // Neighbours of the other colour: near ones spread fine detail, far ones carry good planes
  // across weak texture quickly.
  static const int kOffsets[][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-5, 0}, {5, 0}, {0, -5}, {0, 5}};
  for (int it = 0; it < opt.iterations; ++it) {
    const float depth_range = 0.08f * std::pow(0.5f, float(it));  // relative depth perturbation
    const float normal_range = 0.4f * std::pow(0.5f, float(it));
    for (int colour = 0; colour < 2; ++colour)
      for (int v = margin; v < H - margin; ++v)
        for (int u = margin + ((v + colour + margin) & 1); u < W - margin; u += 2) {
          const std::size_t i = std::size_t(v) * W + u;
          if (!textured[i]) continue;
          const float* rhat = &rhat_all[i * std::size_t(nsamp)];
          const Eigen::Vector3f ray = cost.Ray(float(u), float(v));
          float bd = depth[i], bc = best[i];
          Eigen::Vector3f bn = normal[i];
          auto consider = [&](float d, const Eigen::Vector3f& n) {
            if (!(d > ref.depth_min && d < ref.depth_max)) return;
            const float c = cost.Cost(u, v, rhat, d, n);
            if (c < bc) {
              bc = c;
              bd = d;
              bn = n;
            }
          };
          for (const auto& o : kOffsets) {
            const int nu = u + o[0], nv = v + o[1];
            if (nu < margin || nv < margin || nu >= W - margin || nv >= H - margin) continue;
            const std::size_t j = std::size_t(nv) * W + nu;
            if (!textured[j]) continue;
            // The neighbour's plane, evaluated at this pixel's ray.
            const Eigen::Vector3f& n = normal[j];
            const float denom = n.dot(ray);
            if (denom > -1e-6f) continue;
            const float d = depth[j] * n.dot(cost.Ray(float(nu), float(nv))) / denom;
            consider(d, n);
          }
          const Eigen::Vector3f ray_unit = ray.normalized();
          consider(bd * (1.0f + depth_range * rng.Symmetric()), bn);
          consider(bd, PerturbNormal(rng, bn, ray_unit, normal_range));
          consider(bd * (1.0f + depth_range * rng.Symmetric()), PerturbNormal(rng, bn, ray_unit, normal_range));
          if (it == 0) consider(random_depth(), RandomNormal(rng, ray_unit, 0.8f));
          depth[i] = bd;
          normal[i] = bn;
          best[i] = bc;
        }
  }

  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t i = std::size_t(v) * W + u;
      if (!textured[i] || best[i] > opt.max_cost) continue;
      out.depth.at(v, u) = depth[i];
      out.cost.at(v, u) = best[i];
      for (int c = 0; c < 3; ++c) out.normal.at(v, u, c) = normal[i](c);
      ++out.valid;
    }
  return out;
}

}  // namespace metricsfm::dense
