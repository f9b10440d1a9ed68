// Rendering one view: s x s rays per pixel through the (possibly distorted) camera, Lambertian
// shading under fixed lights (view-independent, so photometric consistency holds as in a real
// matte room), then exposure, gamma, sensor noise and 8-bit quantisation.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <thread>

#include "random.hpp"
#include "textures.hpp"
#include "metricsfm/threads.hpp"
#include "tracer.hpp"

namespace metricsfm {

namespace {

using Eigen::Vector3d;

struct Lights {
  Vector3d sun_dir, fill_dir, lamp;
  double ambient = 0.3, sun = 0.35, fill = 0.15, lamp_power = 0.55;
};

Lights MakeLights(const SynthScene& s) {
  Lights l;
  l.sun_dir = Vector3d(0.45, 0.3, 0.84).normalized();
  l.fill_dir = Vector3d(-0.6, -0.5, 0.6).normalized();
  l.lamp = Vector3d(s.width / 2, s.depth / 2, s.ceiling - 0.3);
  return l;
}

Vector3d Shade(const synth::Tracer& tracer, const SynthScene& scene, const Lights& l, const Vector3d& o,
               const Vector3d& d) {
  synth::Hit hit;
  if (!tracer.Trace(o, d, hit)) return Vector3d::Zero();
  const Material& m = scene.materials[static_cast<std::size_t>(hit.material)];
  const Vector3d albedo = synth::Albedo(m, hit.u, hit.v);
  if (m.kind == MaterialKind::kGlass) return albedo;  // daylight through a window
  const Vector3d p = o + hit.t * d;
  const Vector3d to_lamp = l.lamp - p;
  const double dist2 = to_lamp.squaredNorm();
  const double lamp = l.lamp_power * std::max(0.0, hit.normal.dot(to_lamp) / std::sqrt(dist2)) / (1.0 + 0.08 * dist2);
  const double light = l.ambient + l.sun * std::max(0.0, hit.normal.dot(l.sun_dir)) +
                       l.fill * std::max(0.0, hit.normal.dot(l.fill_dir)) + lamp;
  return albedo * light;
}

// Standard normal from a pixel's own hash (independent of thread scheduling).
double PixelNoise(std::uint64_t seed, int x, int y, int c) {
  const double u1 = 1.0 - synth::Hash3(x, y, c, seed), u2 = synth::Hash3(x, y, c + 3, seed);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

RenderedImage RenderView(const SynthScene& scene, const SynthConfig& cfg, std::size_t index) {
  const synth::Tracer tracer(scene);
  const Lights lights = MakeLights(scene);
  const int W = cfg.width, H = cfg.height, ss = std::max(1, cfg.supersample);
  const int blur = std::max(1, cfg.motion_blur_samples);
  const SynthCameraPose& pose = scene.poses.at(index);
  const SynthCameraPose& next = scene.poses[std::min(index + 1, scene.poses.size() - 1)];
  // Sub-frame poses over half the frame interval, for motion blur.
  std::vector<Eigen::Matrix3d> Rs;
  std::vector<Vector3d> Cs;
  const Eigen::Quaterniond q0(pose.R_cam_to_world), q1(next.R_cam_to_world);
  for (int b = 0; b < blur; ++b) {
    const double t = blur == 1 ? 0.0 : 0.5 * b / (blur - 1);
    Rs.push_back(q0.slerp(t, q1).toRotationMatrix());
    Cs.push_back(pose.center + t * (next.center - pose.center));
  }

  // Exposure: a gain per image, the same for every pixel.
  synth::Rng exposure_rng(cfg.seed * 7919 + index);
  const double gain = 1.0 + cfg.exposure_jitter * (2.0 * exposure_rng.Uniform() - 1.0);
  const std::uint64_t noise_seed = synth::SplitMix64(cfg.seed * 104729 + index);

  RenderedImage img;
  img.width = W;
  img.height = H;
  img.bgr.assign(static_cast<std::size_t>(W) * H * 3, 0);

  const int threads = EffectiveThreads(cfg.threads);
  auto render_rows = [&](int worker) {
    std::vector<Vector3d> rays(static_cast<std::size_t>(ss) * ss);  // a pixel's camera rays, for every sub-frame
    for (int y = worker; y < H; y += threads) {
      for (int x = 0; x < W; ++x) {
        for (int j = 0; j < ss; ++j)
          for (int i = 0; i < ss; ++i)  // COLMAP's pixel convention: pixel (x, y) covers [x, x + 1) x [y, y + 1).
            rays[static_cast<std::size_t>(j * ss + i)] =
                scene.camera.Unproject(Eigen::Vector2d(x + (i + 0.5) / ss, y + (j + 0.5) / ss));
        Vector3d sum = Vector3d::Zero();
        for (int b = 0; b < blur; ++b)
          for (const Vector3d& camera_ray : rays)
            sum += Shade(tracer, scene, lights, Cs[static_cast<std::size_t>(b)], Rs[static_cast<std::size_t>(b)] * camera_ray);
        const Vector3d linear = sum / (ss * ss * blur) * gain;
        for (int c = 0; c < 3; ++c) {
          const double srgb = std::pow(std::clamp(linear[c], 0.0, 1.0), 1.0 / 2.2) * 255.0 +
                              cfg.noise_sigma * PixelNoise(noise_seed, x, y, c);
          // OpenCV's channel order is BGR.
          img.bgr[(static_cast<std::size_t>(y) * W + x) * 3 + (2 - c)] =
              static_cast<std::uint8_t>(std::clamp(std::lround(srgb), 0l, 255l));
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(render_rows, t);
  render_rows(0);
  for (auto& t : pool) t.join();
  return img;
}

}  // namespace metricsfm
