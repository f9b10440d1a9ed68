// Camera intrinsics and the three capture paths. Poses are camera-to-world in COLMAP's camera
// convention (x right, y down, z forward), in a right-handed world with z up.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "layout.hpp"

namespace metricsfm::synth {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

void SetCamera(const SynthConfig& cfg, SynthScene& s) {
  const double f = (cfg.width / 2.0) / std::tan(cfg.hfov_deg * kDeg / 2.0);
  s.camera = MakeCamera(CameraModelId::kSimpleRadial, static_cast<std::uint64_t>(cfg.width),
                        static_cast<std::uint64_t>(cfg.height), f);
  s.camera.camera_id = 1;
  s.camera.params[3] = cfg.k1;
}

// Camera axes looking along yaw (about +z) with `pitch` downwards and `roll` about the view.
Matrix3d LookRotation(double yaw, double pitch, double roll) {
  const Vector3d forward(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), -std::sin(pitch));
  const Vector3d right = forward.cross(Vector3d::UnitZ()).normalized();
  const Vector3d down = forward.cross(right);
  Matrix3d R;
  R.col(0) = right;
  R.col(1) = down;
  R.col(2) = forward;
  return R * Eigen::AngleAxisd(roll, Vector3d::UnitZ()).toRotationMatrix();
}

// Smooth noise in [-1, 1] along a path parameter.
double Wobble(double t, std::uint64_t seed) { return 2.0 * ValueNoise(t, 0.5, seed) - 1.0; }

std::string FrameName(int i, const char* prefix) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s%04d", prefix, i);
  return buf;
}

namespace {

struct Loop {
  Vector2d center;
  Vector2d radii;
  // Point at angle a, with a slowly varying radius so the loop is not a perfect ellipse.
  Vector2d At(double a, std::uint64_t seed) const {
    const double r = 1.0 + 0.12 * Wobble(a * 1.3, seed);
    return center + Vector2d(radii.x() * r * std::cos(a), radii.y() * r * std::sin(a));
  }
};

Loop WalkLoop(const SynthScene& s) {
  const double inset_x = std::min(1.0, s.width * 0.28), inset_y = std::min(1.0, s.depth * 0.28);
  return {{s.width / 2, s.depth / 2}, {s.width / 2 - inset_x, s.depth / 2 - inset_y}};
}

constexpr double kBlockClearance = 0.6;  // metres between a camera and the corner block

// Whether p stands in the corner block (grown by the clearance), and if so the nearest place beside it.
bool InBlock(const SynthScene& s, const Vector2d& p, Vector2d* moved = nullptr) {
  if (s.corner_block < 0) return false;
  const Box& b = s.boxes[static_cast<std::size_t>(s.corner_block)];
  if (b.yaw != 0) {  // a chamfer's block: out through its one face towards the room (local +y)
    const Vector2d n(-std::sin(b.yaw), std::cos(b.yaw));
    const double gap = n.dot(p - b.center.head<2>()) - b.half.y() - kBlockClearance;
    if (gap >= 0) return false;
    if (moved) *moved = p - gap * n;
    return true;
  }
  const Vector2d lo = b.center.head<2>() - b.half.head<2>() - Vector2d::Constant(kBlockClearance);
  const Vector2d hi = b.center.head<2>() + b.half.head<2>() + Vector2d::Constant(kBlockClearance);
  if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) return false;
  if (moved) {
    // Out through the block's faces that look into the room (the others stand against the outer walls).
    const double x = b.center.x() < s.width / 2 ? hi.x() : lo.x(), y = b.center.y() < s.depth / 2 ? hi.y() : lo.y();
    *moved = std::abs(x - p.x()) < std::abs(y - p.y()) ? Vector2d(x, p.y()) : Vector2d(p.x(), y);
  }
  return true;
}

}  // namespace

void GenerateCameras(const SynthConfig& cfg, Rng& rng, SynthScene& s) {
  SetCamera(cfg, s);
  const std::uint64_t seed = rng.Next();
  const Loop loop = WalkLoop(s);
  const double pitch_lo = cfg.min_pitch_deg * kDeg, pitch_hi = cfg.max_pitch_deg * kDeg;
  auto height_at = [&](double t) {
    return cfg.min_camera_height + (cfg.max_camera_height - cfg.min_camera_height) * (0.5 + 0.5 * Wobble(t, seed + 1));
  };
  auto pitch_at = [&](double t) { return pitch_lo + (pitch_hi - pitch_lo) * (0.5 + 0.5 * Wobble(t, seed + 2)); };
  auto roll_at = [&](double t) { return cfg.roll_jitter_deg * kDeg * Wobble(t * 3.0, seed + 3); };

  const int n = cfg.num_images;
  const double start = rng.Uniform(0, 2 * M_PI);
  // Arc length of the loop, for the video's walking speed.
  double perimeter = 0;
  for (int k = 0; k < 720; ++k)
    perimeter += (loop.At(start + (k + 1) * 2 * M_PI / 720, seed) - loop.At(start + k * 2 * M_PI / 720, seed)).norm();

  for (int i = 0; i < n; ++i) {
    SynthCameraPose pose;
    if (cfg.path == CapturePath::kCollection) {
      // Scattered viewpoints in the free middle of the room, each looking at a random target.
      Vector2d p;
      do {
        p = {rng.Uniform(s.width / 2 - loop.radii.x(), s.width / 2 + loop.radii.x()),
             rng.Uniform(s.depth / 2 - loop.radii.y(), s.depth / 2 + loop.radii.y())};
      } while (InBlock(s, p));
      Vector2d target;
      do {
        target = {rng.Uniform(0.2, s.width - 0.2), rng.Uniform(0.2, s.depth - 0.2)};
      } while ((target - p).norm() < 1.5);
      const double yaw = std::atan2(target.y() - p.y(), target.x() - p.x());
      pose.center = Vector3d(p.x(), p.y(), rng.Uniform(cfg.min_camera_height, cfg.max_camera_height));
      pose.R_cam_to_world = LookRotation(yaw, rng.Uniform(pitch_lo, pitch_hi),
                                         rng.Uniform(-1, 1) * cfg.roll_jitter_deg * kDeg);
      pose.name = FrameName(i, "img_");
    } else {
      // Walking round the room looking inwards; video advances at walking speed, a photo walk
      // spreads its images over one loop.
      double a;
      if (cfg.path == CapturePath::kVideo) {
        pose.timestamp = i / cfg.video_fps;
        a = start + 2 * M_PI * (cfg.video_speed * pose.timestamp) / perimeter;
        pose.name = FrameName(i, "frame_");
      } else {
        a = start + 2 * M_PI * i / n;
        pose.name = FrameName(i, "img_");
      }
      Vector2d p = loop.At(a, seed);
      InBlock(s, p, &p);
      const Vector2d inward = loop.center - p;
      const double yaw = std::atan2(inward.y(), inward.x()) + 0.45 * Wobble(a * 2.0, seed + 4);
      pose.center = Vector3d(p.x(), p.y(), height_at(a * 2.0));
      pose.R_cam_to_world = LookRotation(yaw, pitch_at(a * 2.5), roll_at(a * 4.0));
    }
    s.poses.push_back(pose);
  }
}

}  // namespace metricsfm::synth
