// Flats: 2-4 rooms split by partitions with one doorway each (docs/synth.md, "Flats").
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <queue>
#include <set>
#include <map>

#include "metricsfm/error.hpp"
#include "metricsfm/synth.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

using Eigen::Vector2d;

// An axis-aligned floor rectangle.
struct Rect {
  double x0, y0, x1, y1;
};

Rect Footprint(const Box& b) {  // the box's rotated footprint's bounds
  const double c = std::abs(std::cos(b.yaw)), s = std::abs(std::sin(b.yaw));
  const double ex = b.half.x() * c + b.half.y() * s, ey = b.half.x() * s + b.half.y() * c;
  return {b.center.x() - ex, b.center.y() - ey, b.center.x() + ex, b.center.y() + ey};
}

bool Overlaps(const Rect& a, const Rect& b, double eps) {
  return a.x0 < b.x1 - eps && b.x0 < a.x1 - eps && a.y0 < b.y1 - eps && b.y0 < a.y1 - eps;
}

// Whether a box's rotated footprint overlaps an axis-aligned rectangle by more than eps (separating axes).
bool FootprintOverlaps(const Box& b, const Rect& r, double eps) {
  const Vector2d u(std::cos(b.yaw), std::sin(b.yaw)), v(-u.y(), u.x());
  const Vector2d rc((r.x0 + r.x1) / 2, (r.y0 + r.y1) / 2), rh((r.x1 - r.x0) / 2, (r.y1 - r.y0) / 2);
  const Vector2d d = b.center.head<2>() - rc;
  for (const Vector2d& axis : {Vector2d(1, 0), Vector2d(0, 1), u, v}) {
    const double box_r = b.half.x() * std::abs(u.dot(axis)) + b.half.y() * std::abs(v.dot(axis));
    const double rect_r = rh.x() * std::abs(axis.x()) + rh.y() * std::abs(axis.y());
    if (std::abs(d.dot(axis)) >= box_r + rect_r - eps) return false;
  }
  return true;
}

double Distance(const Rect& r, const Vector2d& p) {
  const double dx = std::max({r.x0 - p.x(), 0.0, p.x() - r.x1}), dy = std::max({r.y0 - p.y(), 0.0, p.y() - r.y1});
  return std::hypot(dx, dy);
}

Rect RoomRect(const SynthRoom& r) { return {r.x0, r.y0, r.x1, r.y1}; }

// The floor kept free on either side of a doorway: its width, 1 m deep beyond each face.
Rect ClearZone(const SynthDoorway& d) {
  const double across = d.thickness / 2 + 1.0, along = d.width / 2;
  return d.axis == 0 ? Rect{d.center.x() - across, d.center.y() - along, d.center.x() + across, d.center.y() + along}
                     : Rect{d.center.x() - along, d.center.y() - across, d.center.x() + along, d.center.y() + across};
}

bool InsideBox3(const Box& b, const Eigen::Vector3d& p) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const Eigen::Vector3d q = p - b.center;
  const Eigen::Vector3d l(c * q.x() + s * q.y(), -s * q.x() + c * q.y(), q.z());
  return (l.cwiseAbs() - b.half).maxCoeff() < 0;
}

// Rooms 2, 3, 4 and drawn (0) in turn; the walk on odd seeds, the collection on even ones.
SynthConfig FlatConfig(std::uint64_t seed) {
  SynthConfig cfg = SynthPreset("flat");
  cfg.seed = seed;
  cfg.rooms = static_cast<int>(seed % 4) == 3 ? 0 : 2 + static_cast<int>(seed % 4);
  if (seed % 2 == 0) cfg.path = CapturePath::kCollection;
  return cfg;
}

bool IsFullHeight(const Box& b, double ceiling) {
  return std::abs(b.center.z() - b.half.z()) < 1e-9 && std::abs(b.center.z() + b.half.z() - ceiling) < 1e-9;
}

// Every partition: two full-height pieces and a lintel, the gap between the pieces the doorway,
// each end on an outer wall or on another partition's face.
void CheckPartitions(const SynthScene& s) {
  ASSERT_EQ(s.doorways.size() + 1, s.rooms.size());
  ASSERT_EQ(s.partition_boxes.size(), 3 * s.doorways.size());
  for (const SynthDoorway& d : s.doorways) {
    EXPECT_GE(d.width, 0.8);
    EXPECT_LE(d.width, 0.9);
    EXPECT_GE(d.height, 2.0);
    EXPECT_LE(d.height, 2.1);
    EXPECT_GE(d.thickness, 0.10);
    EXPECT_LE(d.thickness, 0.12);
    const int a = d.axis, along = 1 - a;  // a: the partition's normal axis
    std::vector<Box> pieces, lintels;
    for (int i : s.partition_boxes) {
      const Box& b = s.boxes[static_cast<std::size_t>(i)];
      if (std::abs(b.center[a] - d.center[a]) > 1e-9 || std::abs(b.half[a] - d.thickness / 2) > 1e-9) continue;
      (IsFullHeight(b, s.ceiling) ? pieces : lintels).push_back(b);
    }
    ASSERT_EQ(pieces.size(), 2u) << "one opening per partition";
    ASSERT_EQ(lintels.size(), 1u);
    std::sort(pieces.begin(), pieces.end(), [&](const Box& p, const Box& q) { return p.center[along] < q.center[along]; });
    const double gap_lo = pieces[0].center[along] + pieces[0].half[along], gap_hi = pieces[1].center[along] - pieces[1].half[along];
    EXPECT_NEAR(gap_hi - gap_lo, d.width, 1e-9);
    EXPECT_NEAR((gap_lo + gap_hi) / 2, d.center[along], 1e-9);
    EXPECT_NEAR(2 * lintels[0].half[along], d.width, 1e-9);
    EXPECT_NEAR(lintels[0].center.z() - lintels[0].half.z(), d.height, 1e-9);
    EXPECT_NEAR(lintels[0].center.z() + lintels[0].half.z(), s.ceiling, 1e-9);
    // Wall to wall: each end meets the outer wall or the face of a partition across it.
    const double span = along == 0 ? s.width : s.depth;
    for (double end : {pieces[0].center[along] - pieces[0].half[along], pieces[1].center[along] + pieces[1].half[along]}) {
      bool met = std::abs(end) < 1e-9 || std::abs(end - span) < 1e-9;
      for (int i : s.partition_boxes) {
        const Box& b = s.boxes[static_cast<std::size_t>(i)];
        if (!IsFullHeight(b, s.ceiling) || std::abs(b.half[along] - d.thickness / 2) > 1e-9) continue;  // across this one
        const bool face = std::abs(b.center[along] - b.half[along] - end) < 1e-9 || std::abs(b.center[along] + b.half[along] - end) < 1e-9;
        met = met || (face && std::abs(b.center[a] - d.center[a]) <= b.half[a] + 1e-9);
      }
      EXPECT_TRUE(met) << "a partition ends at " << end << " in mid-floor";
    }
  }
}

// Flood fill over a 5 cm grid of the floor, blocked where a partition stands at knee height: the
// free floor must be one region reaching every room.
void CheckReachable(const SynthScene& s) {
  const double cell = 0.05;
  const int nx = static_cast<int>(s.width / cell), ny = static_cast<int>(s.depth / cell);
  std::vector<int> state(static_cast<std::size_t>(nx * ny), 0);  // 0 free, 1 blocked, 2 reached
  auto centre = [&](int i, int j) { return Eigen::Vector3d((i + 0.5) * cell, (j + 0.5) * cell, 0.5); };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int b : s.partition_boxes)
        if (InsideBox3(s.boxes[static_cast<std::size_t>(b)], centre(i, j))) state[static_cast<std::size_t>(i * ny + j)] = 1;
  const SynthRoom& r0 = s.rooms[0];
  std::queue<std::pair<int, int>> open;
  open.push({static_cast<int>((r0.x0 + r0.x1) / 2 / cell), static_cast<int>((r0.y0 + r0.y1) / 2 / cell)});
  while (!open.empty()) {
    const auto [i, j] = open.front();
    open.pop();
    if (i < 0 || j < 0 || i >= nx || j >= ny || state[static_cast<std::size_t>(i * ny + j)] != 0) continue;
    state[static_cast<std::size_t>(i * ny + j)] = 2;
    for (const auto& [di, dj] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) open.push({i + di, j + dj});
  }
  std::vector<int> reached(s.rooms.size(), 0);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const int st = state[static_cast<std::size_t>(i * ny + j)];
      ASSERT_NE(st, 0) << "free floor at " << centre(i, j).transpose() << " not reached";
      for (std::size_t r = 0; r < s.rooms.size(); ++r)
        if (st == 2 && Distance(RoomRect(s.rooms[r]), centre(i, j).head<2>()) == 0) ++reached[r];
    }
  for (std::size_t r = 0; r < s.rooms.size(); ++r) EXPECT_GT(reached[r], 100) << "room " << r;
}

}  // namespace

TEST(SynthFlat, PartitionsRunWallToWallWithOneDoorwayEachAndEveryRoomIsReachable) {
  int counts[5] = {0, 0, 0, 0, 0};
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    const SynthConfig cfg = FlatConfig(seed);
    const SynthScene s = GenerateScene(cfg);
    SCOPED_TRACE("seed " + std::to_string(seed) + ", rooms " + std::to_string(cfg.rooms));
    ASSERT_GE(s.rooms.size(), 2u);
    ASSERT_LE(s.rooms.size(), 4u);
    if (cfg.rooms > 1) {
      EXPECT_EQ(s.rooms.size(), static_cast<std::size_t>(cfg.rooms));
    }
    ++counts[s.rooms.size()];
    EXPECT_GE(s.width, 7.0);
    EXPECT_LE(s.width, 12.0);
    EXPECT_GE(s.depth, 5.0);
    EXPECT_LE(s.depth, 9.0);
    double area = 0;
    for (std::size_t r = 0; r < s.rooms.size(); ++r) {
      const SynthRoom& room = s.rooms[r];
      EXPECT_GE(std::min(room.x1 - room.x0, room.y1 - room.y0), 2.5);
      EXPECT_GE(room.x0, 0);
      EXPECT_GE(room.y0, 0);
      EXPECT_LE(room.x1, s.width);
      EXPECT_LE(room.y1, s.depth);
      area += (room.x1 - room.x0) * (room.y1 - room.y0);
      for (std::size_t q = 0; q < r; ++q) EXPECT_FALSE(Overlaps(RoomRect(room), RoomRect(s.rooms[q]), 1e-9));
    }
    EXPECT_LT(area, s.width * s.depth);
    EXPECT_GT(area, s.width * s.depth - 0.12 * (s.width + s.depth) * 3);  // the rest is partitions
    CheckPartitions(s);
    CheckReachable(s);
  }
  EXPECT_GT(counts[2], 0);
  EXPECT_GT(counts[3], 0);
  EXPECT_GT(counts[4], 0);
}

TEST(SynthFlat, FurnitureStaysInItsRoomAndClearOfTheDoorways) {
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    const SynthScene s = GenerateScene(FlatConfig(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::vector<int> furnished(s.rooms.size(), 0);
    for (const SceneObject& o : s.objects) {
      int home = -1;
      for (int b : o.boxes) {
        const Rect f = Footprint(s.boxes[static_cast<std::size_t>(b)]);
        int in = -1;
        for (std::size_t r = 0; r < s.rooms.size(); ++r) {
          const SynthRoom& room = s.rooms[r];
          if (f.x0 >= room.x0 - 1e-6 && f.y0 >= room.y0 - 1e-6 && f.x1 <= room.x1 + 1e-6 && f.y1 <= room.y1 + 1e-6) in = static_cast<int>(r);
        }
        EXPECT_GE(in, 0) << FurnitureClassName(o.cls) << " part outside every room";
        const Box& box = s.boxes[static_cast<std::size_t>(b)];
        EXPECT_GE(box.center.z() - box.half.z(), -1e-9);
        EXPECT_LE(box.center.z() + box.half.z(), s.ceiling + 1e-9);
        if (home < 0) home = in;
        EXPECT_EQ(in, home) << FurnitureClassName(o.cls) << " spans two rooms";
        for (const SynthDoorway& d : s.doorways)
          EXPECT_FALSE(FootprintOverlaps(s.boxes[static_cast<std::size_t>(b)], ClearZone(d), 1e-6)) << FurnitureClassName(o.cls) << " in front of a doorway";
      }
      if (home >= 0 && o.cls != FurnitureClass::kClutter && o.cls != FurnitureClass::kPicture) ++furnished[static_cast<std::size_t>(home)];
    }
    for (std::size_t r = 0; r < s.rooms.size(); ++r) EXPECT_GT(furnished[r], 0) << "room " << r << " is bare";
  }
}

TEST(SynthFlat, CamerasGoThroughEveryRoomClearOfWallsAndFurniture) {
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    const SynthConfig cfg = FlatConfig(seed);
    const SynthScene s = GenerateScene(cfg);
    SCOPED_TRACE("seed " + std::to_string(seed));
    ASSERT_EQ(s.poses.size(), 120u);
    std::vector<int> per_room(s.rooms.size(), 0);
    for (std::size_t i = 0; i < s.poses.size(); ++i) {
      const SynthCameraPose& p = s.poses[i];
      const Vector2d c = p.center.head<2>();
      for (const Box& b : s.boxes) EXPECT_FALSE(InsideBox3(b, p.center)) << p.name << " inside a box";
      EXPECT_GE(std::min({c.x(), c.y(), s.width - c.x(), s.depth - c.y()}), 0.4) << p.name << " at an outer wall";
      for (int b : s.partition_boxes)
        if (IsFullHeight(s.boxes[static_cast<std::size_t>(b)], s.ceiling)) {
          EXPECT_GE(Distance(Footprint(s.boxes[static_cast<std::size_t>(b)]), c), 0.4) << p.name << " at a partition";
        }
      ASSERT_GE(p.room, 0);
      ASSERT_LT(p.room, static_cast<int>(s.rooms.size()));
      ++per_room[static_cast<std::size_t>(p.room)];
      // In its room, or in a doorway of it.
      bool in_doorway = false;
      for (const SynthDoorway& d : s.doorways)
        in_doorway = in_doorway || ((d.rooms[0] == p.room || d.rooms[1] == p.room) && Distance(ClearZone(d), c) == 0);
      EXPECT_TRUE(Distance(RoomRect(s.rooms[static_cast<std::size_t>(p.room)]), c) == 0 || in_doorway) << p.name;
      // The walk steps from room to room only through a doorway between them.
      if (cfg.path == CapturePath::kWalk && i > 0 && s.poses[i - 1].room != p.room) {
        bool joined = false;
        for (const SynthDoorway& d : s.doorways)
          joined = joined || (std::min(d.rooms[0], d.rooms[1]) == std::min(p.room, s.poses[i - 1].room) &&
                              std::max(d.rooms[0], d.rooms[1]) == std::max(p.room, s.poses[i - 1].room));
        EXPECT_TRUE(joined) << p.name << " jumps from room " << s.poses[i - 1].room << " to " << p.room;
      }
    }
    auto area = [](const SynthRoom& r) { return (r.x1 - r.x0) * (r.y1 - r.y0); };
    double total = 0;
    for (const SynthRoom& r : s.rooms) total += area(r);
    // A collection: a tenth (at least two a side) through the doorways, from the side of the room
    // they are taken in, the rest by floor area to within rounding.
    const int sides = 2 * static_cast<int>(s.doorways.size()), through = std::max(2 * sides, 12);
    std::vector<double> expected(s.rooms.size(), 0.0);
    for (int k = 0; k < sides; ++k)
      expected[static_cast<std::size_t>(s.doorways[static_cast<std::size_t>(k / 2)].rooms[k % 2])] +=
          through / sides + (k < through % sides ? 1 : 0);
    for (std::size_t r = 0; r < s.rooms.size(); ++r) {
      EXPECT_GE(per_room[r], 5) << "room " << r;
      if (cfg.path == CapturePath::kCollection) {
        EXPECT_NEAR(per_room[r], expected[r] + (120 - through) * area(s.rooms[r]) / total, 1.0) << "room " << r;
      }
    }
  }
}

TEST(SynthFlat, TheWalkLooksIntoTheRoomsAndAlongThePath) {
  // Looking horizontally along each camera's view, what it faces is well away: into a room or through
  // a doorway, never a wall at arm's length (a camera looking out of its loop would see the wall 1 m off).
  for (std::uint64_t seed = 1; seed <= 16; seed += 2) {
    const SynthScene s = GenerateScene(FlatConfig(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SceneRays rays(s);
    int far = 0;
    for (const SynthCameraPose& p : s.poses) {
      Eigen::Vector3d ahead = p.R_cam_to_world.col(2);
      ahead.z() = 0;
      SceneRayHit hit;
      const double free = rays.Cast(p.center, ahead.normalized(), hit) ? hit.t : 1e9;
      EXPECT_GT(free, 0.4) << p.name;
      if (free > 1.2) ++far;
    }
    EXPECT_GE(far, 0.9 * static_cast<double>(s.poses.size()));
  }
}

TEST(SynthFlat, ApproachingADoorwayTheWalkLooksThroughIt) {
  // Over the last 1.5 m of the walk before it crosses a doorway, most cameras see the opening's
  // middle: a walker looks where he goes, so the rooms either side share a view (looking along the
  // partition, the pictures of the two rooms share nothing and the model splits there).
  int near = 0, seeing = 0;
  for (std::uint64_t seed = 1; seed <= 16; seed += 3) {
    SynthConfig cfg = FlatConfig(seed);
    cfg.path = CapturePath::kWalk;
    cfg.num_images = 800;
    const SynthScene s = GenerateScene(cfg);
    const double half_width = std::tan(0.5 * cfg.hfov_deg * M_PI / 180);
    for (std::size_t i = 1; i < s.poses.size(); ++i) {
      if (s.poses[i].room == s.poses[i - 1].room) continue;
      const SynthDoorway* crossed = nullptr;
      for (const SynthDoorway& d : s.doorways)
        if ((d.rooms[0] == s.poses[i].room && d.rooms[1] == s.poses[i - 1].room) ||
            (d.rooms[1] == s.poses[i].room && d.rooms[0] == s.poses[i - 1].room))
          crossed = &d;
      ASSERT_NE(crossed, nullptr);
      const Eigen::Vector3d door(crossed->center.x(), crossed->center.y(), 1.0);
      double walked = 0;
      for (std::size_t j = i - 1; j > 0 && walked < 1.5; walked += (s.poses[j].center - s.poses[j - 1].center).head<2>().norm(), --j) {
        const Eigen::Vector3d& c = s.poses[j].center;
        if (std::abs(c[crossed->axis] - door[crossed->axis]) < crossed->thickness / 2 + 0.2) continue;  // in the opening
        const Eigen::Vector3d v = s.poses[j].R_cam_to_world.transpose() * (door - c);
        ++near;
        seeing += v.z() > 0 && std::abs(v.x() / v.z()) < half_width;
      }
    }
  }
  ASSERT_GT(near, 100);
  EXPECT_GE(seeing, 0.8 * near) << seeing << " of " << near;
}

TEST(SynthFlat, VideoWalksThroughTheDoorwaysAtWalkingSpeed) {
  SynthConfig cfg = FlatConfig(3);
  cfg.path = CapturePath::kVideo;
  cfg.num_images = 2400;  // 80 s: far enough to pass a doorway
  const SynthScene s = GenerateScene(cfg);
  std::set<int> seen;
  for (std::size_t i = 1; i < s.poses.size(); ++i) {
    const double step = (s.poses[i].center - s.poses[i - 1].center).head<2>().norm();
    ASSERT_LE(step, cfg.video_speed / cfg.video_fps + 1e-9) << s.poses[i].name;
    ASSERT_GE(step, 0.5 * cfg.video_speed / cfg.video_fps) << s.poses[i].name;
    seen.insert(s.poses[i].room);
  }
  EXPECT_GE(seen.size(), 2u);
}

TEST(SynthFlat, TruthJsonDescribesRoomsAndDoorwaysAndTheScanCoversPartitions) {
  test::TempDir dir;
  SynthConfig cfg = SynthPreset("flat");
  cfg.seed = 4;
  cfg.rooms = 3;
  cfg.num_images = 3;
  cfg.width = 64;
  cfg.height = 48;
  cfg.supersample = 1;
  cfg.scan_spacing = 0.1;
  WriteSynthDataset(cfg, dir.path());
  const SynthScene s = GenerateScene(cfg);
  std::ifstream in(dir / "truth.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["room"]["shape"], "flat");
  EXPECT_DOUBLE_EQ(j["room"]["width"].get<double>(), s.width);
  EXPECT_EQ(j["room"]["outline"].size(), 4u);
  ASSERT_EQ(j["rooms"].size(), 3u);
  for (std::size_t r = 0; r < 3; ++r) {
    const auto& jr = j["rooms"][r];
    EXPECT_DOUBLE_EQ(jr["x0"].get<double>(), s.rooms[r].x0);
    EXPECT_DOUBLE_EQ(jr["y1"].get<double>(), s.rooms[r].y1);
    EXPECT_EQ(jr["kind"], RoomKindName(s.rooms[r].kind));
    for (const auto& i : jr["images"]) EXPECT_EQ(j["images"][i.get<std::size_t>()]["room"], r);
  }
  ASSERT_EQ(j["images"].size(), s.poses.size());
  for (std::size_t i = 0; i < s.poses.size(); ++i) EXPECT_EQ(j["images"][i]["room"], s.poses[i].room);
  ASSERT_EQ(j["doorways"].size(), s.doorways.size());
  for (std::size_t k = 0; k < s.doorways.size(); ++k) {
    const auto& jd = j["doorways"][k];
    EXPECT_DOUBLE_EQ(jd["center"][0].get<double>(), s.doorways[k].center.x());
    EXPECT_DOUBLE_EQ(jd["width"].get<double>(), s.doorways[k].width);
    EXPECT_DOUBLE_EQ(jd["height"].get<double>(), s.doorways[k].height);
    EXPECT_EQ(jd["rooms"][1], s.doorways[k].rooms[1]);
  }
  EXPECT_EQ(j["partitions"].size(), s.partition_boxes.size());
  // The scan samples both faces of each partition's pieces.
  const PointCloud scan = SampleScan(s, 0.1);
  for (int b : s.partition_boxes) {
    const Box& box = s.boxes[static_cast<std::size_t>(b)];
    if (!IsFullHeight(box, s.ceiling)) continue;
    const int a = box.half.x() < box.half.y() ? 0 : 1;
    int faces[2] = {0, 0};
    for (const auto& p : scan.positions)
      for (int side = 0; side < 2; ++side)
        if (std::abs(p[a] - (box.center[a] + (side ? 1 : -1) * box.half[a])) < 1e-4 &&
            std::abs(p[1 - a] - box.center[1 - a]) < box.half[1 - a])
          ++faces[side];
    const double expected = 2 * box.half[1 - a] * s.ceiling / (0.1 * 0.1);
    EXPECT_GT(faces[0], 0.3 * expected);
    EXPECT_GT(faces[1], 0.3 * expected);
  }
  // One room has none of the flat's keys and takes the old path.
  EXPECT_TRUE(GenerateScene(SynthPreset("demo")).rooms.empty());
}

TEST(SynthFlat, BadFlatConfigIsAUsageError) {
  SynthConfig c = SynthPreset("flat");
  EXPECT_EQ(c.rooms, 0);
  EXPECT_EQ(c.num_images, 120);
  c.rooms = 5;
  EXPECT_NE(test::ErrorMessage([&] { c.Check(); }, ErrorKind::kUsage).find("--rooms"), std::string::npos);
  c.rooms = 2;
  c.room_shape = RoomShape::kL;
  EXPECT_NE(test::ErrorMessage([&] { c.Check(); }, ErrorKind::kUsage).find("--room-shape"), std::string::npos);
}
