// The capture paths through a flat. The walk (and the video) goes round a loop in each room and
// through the doorways between them, depth first from room 0 and back the same way, so that it
// ends where it began; a collection scatters viewpoints over every room by floor area.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "layout.hpp"

namespace metricsfm::synth {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kDeg = M_PI / 180.0;
constexpr double kStep = 0.02;       // metres between the track's points
constexpr double kApproach = 0.75;   // metres from a partition's face where the walk lines up with its doorway
constexpr double kTurn = 0.6;        // metres either side over which the look direction is averaged
constexpr double kGaze = 1.5;        // metres beyond a doorway that a walker heading for it looks at
constexpr double kLead = 1.5;        // metres of the loop before a doorway over which the look turns to it

double Wrap(double a) { return std::remainder(a, 2 * M_PI); }

// A room's loop: an ellipse inset from its walls as the one-room walk's, its radius varying by up
// to 12 % but periodically, so that the loop closes where the walk leaves it and comes back.
struct RoomLoop {
  Vector2d center, radii;
  double phase[2];
  Vector2d At(double a) const {
    const double r = 1.0 + 0.06 * std::sin(2 * a + phase[0]) + 0.06 * std::sin(3 * a + phase[1]);
    return center + Vector2d(radii.x() * r * std::cos(a), radii.y() * r * std::sin(a));
  }
  double Nearest(const Vector2d& q) const {
    double best = 0, best_d = 1e18;
    for (int k = 0; k < 720; ++k) {
      const double a = k * 2 * M_PI / 720, d = (At(a) - q).squaredNorm();
      if (d < best_d) best_d = d, best = a;
    }
    return best;
  }
};

// The loop's centre and radii (no wobble yet): inset by up to a metre from the room's walls.
RoomLoop MakeLoop(const SynthRoom& r) {
  const double w = r.x1 - r.x0, d = r.y1 - r.y0;
  const double inset_x = std::min(1.0, w * 0.28), inset_y = std::min(1.0, d * 0.28);
  return {{(r.x0 + r.x1) / 2, (r.y0 + r.y1) / 2}, {w / 2 - inset_x, d / 2 - inset_y}, {0, 0}};
}

// The walk as a dense polyline with the direction it looks at each point (unwrapped: no jumps of 2 pi).
class FlatWalk {
 public:
  FlatWalk(const SynthScene& s, Rng& rng) : s_(s) {
    for (const SynthRoom& r : s.rooms) {
      loops_.push_back(MakeLoop(r));
      for (double& phase : loops_.back().phase) phase = rng.Uniform(0, 2 * M_PI);
    }
  }

  void Walk(double entry) {
    Add(loops_[0].At(entry), Inward(0, loops_[0].At(entry)));
    Visit(0, -1, entry);
  }

  std::vector<Vector2d> points;
  std::vector<double> yaws;

 private:
  double Inward(int r, const Vector2d& p) const {
    const Vector2d in = loops_[static_cast<std::size_t>(r)].center - p;
    return std::atan2(in.y(), in.x());
  }
  void Add(const Vector2d& p, double yaw) {
    if (!yaws.empty()) yaw = yaws.back() + Wrap(yaw - yaws.back());
    points.push_back(p);
    yaws.push_back(yaw);
  }
  // Round room r's loop from angle a0 to a1, looking into the room; where the loop leads to a
  // doorway, its last kLead metres turn the look towards `gaze` (through the doorway).
  void Arc(int r, double a0, double a1, const Vector2d* gaze = nullptr) {
    const RoomLoop& loop = loops_[static_cast<std::size_t>(r)];
    const double length = (a1 - a0) * std::max(loop.radii.x(), loop.radii.y());
    const int n = std::max(1, static_cast<int>(std::ceil(length / kStep)));
    for (int k = 1; k <= n; ++k) {
      const Vector2d p = loop.At(a0 + (a1 - a0) * k / n);
      double yaw = Inward(r, p);
      const double left = length * (n - k) / n;
      if (gaze && left < kLead) {
        const double w = 1 - left / kLead, to = std::atan2(gaze->y() - p.y(), gaze->x() - p.x());
        yaw += w * w * (3 - 2 * w) * Wrap(to - yaw);
      }
      Add(p, yaw);
    }
  }
  // Straight on to q, looking the way yaw(point) says.
  template <typename Yaw>
  void Straight(const Vector2d& q, Yaw yaw) {
    const Vector2d from = points.back(), d = q - from;
    const int n = static_cast<int>(std::ceil(d.norm() / kStep));
    for (int k = 1; k <= n; ++k) {
      const Vector2d p = from + d * k / n;
      Add(p, yaw(p));
    }
  }
  // Straight on to q, looking where it goes.
  void Line(const Vector2d& q) {
    const Vector2d d = q - points.back();
    Straight(q, [&](const Vector2d&) { return std::atan2(d.y(), d.x()); });
  }
  // On to q, looking at `target` (a walker heading for a doorway looks through it, not along the wall).
  void LineLookingAt(const Vector2d& q, const Vector2d& target) {
    Straight(q, [&](const Vector2d& p) { return std::atan2(target.y() - p.y(), target.x() - p.x()); });
  }
  // The point in front of doorway k on room r's side, square to the opening.
  Vector2d Approach(const SynthDoorway& d, int r, double beyond = kApproach) const {
    const Vector2d n = d.axis == 0 ? Vector2d(1, 0) : Vector2d(0, 1);
    return d.center + (d.rooms[0] == r ? -1.0 : 1.0) * (d.thickness / 2 + beyond) * n;
  }
  // Round room r from `entry`, turning off through each doorway but the one it came in by when the
  // loop passes nearest it, and back to the loop after the rooms beyond.
  void Visit(int r, int parent, double entry) {
    const RoomLoop& loop = loops_[static_cast<std::size_t>(r)];
    std::vector<std::pair<double, int>> exits;
    for (std::size_t k = 0; k < s_.doorways.size(); ++k) {
      const SynthDoorway& d = s_.doorways[k];
      if (static_cast<int>(k) == parent || (d.rooms[0] != r && d.rooms[1] != r)) continue;
      const double delta = std::fmod(loop.Nearest(Approach(d, r)) - entry + 4 * M_PI, 2 * M_PI);
      exits.push_back({delta, static_cast<int>(k)});
    }
    std::sort(exits.begin(), exits.end());
    double a = entry;
    for (const auto& [delta, k] : exits) {
      const SynthDoorway& d = s_.doorways[static_cast<std::size_t>(k)];
      const int next = d.rooms[0] == r ? d.rooms[1] : d.rooms[0];
      const RoomLoop& there = loops_[static_cast<std::size_t>(next)];
      const Vector2d gaze = Approach(d, next, kGaze);
      Arc(r, a, entry + delta, &gaze);
      a = entry + delta;
      const Vector2d here = points.back(), out = Approach(d, r), in = Approach(d, next);
      const double theta = there.Nearest(in);
      LineLookingAt(out, gaze);
      Line(in);
      Line(there.At(theta));
      Visit(next, k, theta);
      LineLookingAt(in, Approach(d, r, kGaze));
      Line(out);
      Line(here);
    }
    // Back round to where it came in, then out through that doorway.
    if (parent < 0) {
      Arc(r, a, entry + 2 * M_PI);
    } else {
      const SynthDoorway& d = s_.doorways[static_cast<std::size_t>(parent)];
      const Vector2d gaze = Approach(d, d.rooms[0] == r ? d.rooms[1] : d.rooms[0], kGaze);
      Arc(r, a, entry + 2 * M_PI, &gaze);
    }
  }

  const SynthScene& s_;
  std::vector<RoomLoop> loops_;
};

// The room a point is in, or for a point in a doorway the nearer of the two.
int RoomOf(const SynthScene& s, const Vector2d& p) {
  int best = 0;
  double best_d = 1e18;
  for (std::size_t r = 0; r < s.rooms.size(); ++r) {
    const SynthRoom& room = s.rooms[r];
    const double dx = std::max({room.x0 - p.x(), 0.0, p.x() - room.x1}), dy = std::max({room.y0 - p.y(), 0.0, p.y() - room.y1});
    if (dx * dx + dy * dy < best_d) best_d = dx * dx + dy * dy, best = static_cast<int>(r);
  }
  return best;
}

// Walk or video: poses spread over the track by arc length (the video at walking speed), looking
// along the averaged direction with the one-room walk's wobble, height, pitch and roll.
void WalkPoses(const SynthConfig& cfg, Rng& rng, SynthScene& s) {
  const std::uint64_t seed = rng.Next();
  FlatWalk walk(s, rng);
  walk.Walk(rng.Uniform(0, 2 * M_PI));
  const std::size_t m = walk.points.size();
  std::vector<double> at(m, 0.0), sum(m + 1, 0.0), yaw(m);
  for (std::size_t k = 1; k < m; ++k) at[k] = at[k - 1] + (walk.points[k] - walk.points[k - 1]).norm();
  for (std::size_t k = 0; k < m; ++k) sum[k + 1] = sum[k] + walk.yaws[k];
  // A moving average turns the camera smoothly from looking into a room to looking through a doorway.
  for (std::size_t k = 0, lo = 0, hi = 0; k < m; ++k) {
    while (at[lo] < at[k] - kTurn) ++lo;
    while (hi < m && at[hi] <= at[k] + kTurn) ++hi;
    yaw[k] = (sum[hi] - sum[lo]) / static_cast<double>(hi - lo);
  }
  const double length = at.back(), pitch_lo = cfg.min_pitch_deg * kDeg, pitch_hi = cfg.max_pitch_deg * kDeg;
  for (int i = 0; i < cfg.num_images; ++i) {
    SynthCameraPose pose;
    double along;
    if (cfg.path == CapturePath::kVideo) {
      pose.timestamp = i / cfg.video_fps;
      along = cfg.video_speed * pose.timestamp;
      pose.name = FrameName(i, "frame_");
    } else {
      along = length * i / cfg.num_images;
      pose.name = FrameName(i, "img_");
    }
    const double on = std::fmod(along, length);
    const std::size_t k = std::min<std::size_t>(m - 2, static_cast<std::size_t>(std::upper_bound(at.begin(), at.end(), on) - at.begin()) - 1);
    const double f = std::clamp((on - at[k]) / std::max(1e-12, at[k + 1] - at[k]), 0.0, 1.0);
    const Vector2d p = walk.points[k] + f * (walk.points[k + 1] - walk.points[k]);
    const double u = along / 2.5;  // the one-room walk's angle advances about this fast per metre
    const double height = cfg.min_camera_height + (cfg.max_camera_height - cfg.min_camera_height) * (0.5 + 0.5 * Wobble(u * 2.0, seed + 1));
    const double pitch = pitch_lo + (pitch_hi - pitch_lo) * (0.5 + 0.5 * Wobble(u * 2.5, seed + 2));
    pose.center = Vector3d(p.x(), p.y(), height);
    pose.R_cam_to_world = LookRotation(yaw[k] + f * (yaw[k + 1] - yaw[k]) + 0.45 * Wobble(u * 2.0, seed + 4), pitch,
                                       cfg.roll_jitter_deg * kDeg * Wobble(u * 4.0 * 3.0, seed + 3));
    s.poses.push_back(pose);
  }
}

// A photo from p (at a drawn height) aimed at `target`, pitched down min_pitch_deg to `max_pitch_deg`.
SynthCameraPose PhotoAt(const SynthConfig& cfg, Rng& rng, const Vector2d& p, const Vector2d& target, double max_pitch_deg) {
  SynthCameraPose pose;
  pose.center = Vector3d(p.x(), p.y(), rng.Uniform(cfg.min_camera_height, cfg.max_camera_height));
  pose.R_cam_to_world = LookRotation(std::atan2(target.y() - p.y(), target.x() - p.x()),
                                     rng.Uniform(cfg.min_pitch_deg, max_pitch_deg) * kDeg,
                                     rng.Uniform(-1, 1) * cfg.roll_jitter_deg * kDeg);
  return pose;
}

// A photo of `room` from p, aimed at a point of the room at least the one-room collection's 1.5 m
// away where the room allows.
SynthCameraPose PhotoInRoom(const SynthConfig& cfg, Rng& rng, const SynthRoom& room, const Vector2d& p) {
  const double reach = std::min(1.5, 0.5 * std::min(room.x1 - room.x0, room.y1 - room.y0));
  Vector2d target = p;
  for (int tries = 0; tries < 100 && (target - p).norm() < reach; ++tries) {
    const Vector2d q(rng.Uniform(room.x0 + 0.2, room.x1 - 0.2), rng.Uniform(room.y0 + 0.2, room.y1 - 0.2));
    if ((q - p).norm() > (target - p).norm()) target = q;
  }
  return PhotoAt(cfg, rng, p, target, cfg.max_pitch_deg);
}

// A photo through doorway d from its side `from` (0 or 1), as one shows how rooms join: 0.5-1 m in
// front of the opening (in the floor kept clear there), aimed 1-3 m into the room beyond, pitched at
// most 20 degrees down so that the room beyond fills the opening rather than the floor at one's feet.
SynthCameraPose PhotoThroughDoorway(const SynthConfig& cfg, Rng& rng, const SynthDoorway& d, int from) {
  const Vector2d n = (d.axis == 0 ? Vector2d(1, 0) : Vector2d(0, 1)) * (from == 0 ? 1.0 : -1.0);
  const Vector2d t(-n.y(), n.x());
  const Vector2d p = d.center - n * (d.thickness / 2 + rng.Uniform(0.5, 1.0)) + t * rng.Uniform(-0.3, 0.3);
  const Vector2d target = d.center + n * (d.thickness / 2 + rng.Uniform(1.0, 3.0)) + t * rng.Uniform(-0.4, 0.4);
  return PhotoAt(cfg, rng, p, target, std::min(cfg.max_pitch_deg, 20.0));
}

// Collection: a tenth of the photos (at least two from each side of each doorway) through the
// doorways, the rest shared among the rooms by floor area (largest remainders); all in a random order.
void CollectionPoses(const SynthConfig& cfg, Rng& rng, SynthScene& s) {
  const std::size_t n = s.rooms.size(), sides = 2 * s.doorways.size();
  const int through = std::min(cfg.num_images / 3, std::max(2 * static_cast<int>(sides), cfg.num_images / 10));
  const int in_rooms = cfg.num_images - through;
  std::vector<double> area(n);
  for (std::size_t r = 0; r < n; ++r) area[r] = (s.rooms[r].x1 - s.rooms[r].x0) * (s.rooms[r].y1 - s.rooms[r].y0);
  const double total = std::accumulate(area.begin(), area.end(), 0.0);
  std::vector<int> count(n);
  std::vector<std::pair<double, std::size_t>> rest;
  int given = 0;
  for (std::size_t r = 0; r < n; ++r) {
    const double share = in_rooms * area[r] / total;
    count[r] = static_cast<int>(share);
    given += count[r];
    rest.push_back({-(share - count[r]), r});
  }
  std::sort(rest.begin(), rest.end());
  for (int k = 0; given < in_rooms; ++k, ++given) ++count[rest[static_cast<std::size_t>(k) % n].second];
  // Rooms as 0 .. n-1, doorway sides as -1 - side.
  std::vector<int> order;
  for (std::size_t r = 0; r < n; ++r) order.insert(order.end(), static_cast<std::size_t>(count[r]), static_cast<int>(r));
  for (int k = 0; k < through; ++k) order.push_back(-1 - static_cast<int>(static_cast<std::size_t>(k) % sides));
  for (int i = static_cast<int>(order.size()) - 1; i > 0; --i) std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(rng.UniformInt(0, i))]);
  for (int i = 0; i < cfg.num_images; ++i) {
    const int what = order[static_cast<std::size_t>(i)];
    SynthCameraPose pose;
    if (what < 0) {
      const auto side = static_cast<std::size_t>(-1 - what);
      pose = PhotoThroughDoorway(cfg, rng, s.doorways[side / 2], static_cast<int>(side % 2));
    } else {
      const SynthRoom& room = s.rooms[static_cast<std::size_t>(what)];
      const RoomLoop loop = MakeLoop(room);
      const Vector2d p(rng.Uniform(loop.center.x() - loop.radii.x(), loop.center.x() + loop.radii.x()),
                       rng.Uniform(loop.center.y() - loop.radii.y(), loop.center.y() + loop.radii.y()));
      pose = PhotoInRoom(cfg, rng, room, p);
    }
    pose.name = FrameName(i, "img_");
    s.poses.push_back(pose);
  }
}

}  // namespace

void GenerateFlatCameras(const SynthConfig& cfg, Rng& rng, SynthScene& s) {
  SetCamera(cfg, s);
  if (cfg.path == CapturePath::kCollection) CollectionPoses(cfg, rng, s);
  else WalkPoses(cfg, rng, s);
  for (SynthCameraPose& p : s.poses) p.room = RoomOf(s, p.center.head<2>());
}

}  // namespace metricsfm::synth
