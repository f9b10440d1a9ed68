// Doors in the walls of generated clouds: a leaf proud of the wall, a leaf set back in a reveal,
// an opening that shows the next room, a wall seen only to 1.6 m (a lower bound on the height),
// and the things that are not doors (a cabinet, a window, a poster, a niche, a wide recess).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "expect_covers.hpp"
#include "metricsfm/measure.hpp"

using namespace metricsfm;
using metricsfm::test::ExpectCovers;

namespace {

// What stands in front of (d > 0), on (d = 0) or behind (d < 0) the wall at u = kW, over an
// interval of v (along the wall) and z.
struct Patch {
  double v0, v1, z0, z1, d;
};

constexpr double kW = 4.0, kL = 5.0, kSpacing = 0.025;

// A 4 x 5 m room: floor, the walls at v = 0, v = kL and u = 0 plain to 2.6 m, and the wall at
// u = kW seen to `seen_top` with the patches replacing the plane where they are. 7 mm noise.
RoomInputs Room(const std::vector<Patch>& patches, double seen_top = 2.6) {
  RoomInputs in;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.007);
  auto segment = [&](SegmentClass kind, bool floor) {
    PlaneSegment s;
    s.id = static_cast<int>(in.segments.size());
    s.kind = kind;
    s.is_floor = floor;
    in.segments.push_back(s);
    return s.id;
  };
  auto add = [&](int label, double u, double v, double z) {
    in.points.emplace_back(static_cast<float>(u + noise(rng)), static_cast<float>(v + noise(rng)), static_cast<float>(z + noise(rng)));
    in.labels.push_back(label);
  };
  const int floor = segment(SegmentClass::kHorizontal, true);
  for (double u = 0; u <= kW; u += 0.05)
    for (double v = 0; v <= kL; v += 0.05) add(floor, u, v, 0);
  const int w0 = segment(SegmentClass::kVertical, false), w1 = segment(SegmentClass::kVertical, false),
            w2 = segment(SegmentClass::kVertical, false), w3 = segment(SegmentClass::kVertical, false);
  for (double t = 0; t <= kW; t += kSpacing)
    for (double z = 0.02; z <= 2.6; z += kSpacing) {
      add(w0, t, 0, z);
      add(w1, t, kL, z);
    }
  for (double v = 0; v <= kL; v += kSpacing)
    for (double z = 0.02; z <= 2.6; z += kSpacing) {
      add(w2, 0, v, z);
      const Patch* in_patch = nullptr;
      for (const auto& p : patches)
        if (v >= p.v0 && v < p.v1 && z >= p.z0 && z < p.z1) in_patch = &p;
      if (in_patch) add(-1, kW - in_patch->d, v, z);
      else if (z <= seen_top) add(w3, kW, v, z);
    }
  in.scale_rel_sigma = 0.01;
  return in;
}

std::vector<DoorMeasure> Doors(const std::vector<Patch>& patches, double seen_top = 2.6) {
  return MeasureRoom(Room(patches, seen_top)).doors;
}

}  // namespace

TEST(Doors, ALeafProudOfTheWallWithItsWidthAndHeight) {
  const auto doors = Doors({{1.20, 2.10, 0.0, 2.05, 0.035}});
  ASSERT_EQ(doors.size(), 1u);
  EXPECT_EQ(doors[0].kind, "leaf");
  ExpectCovers(doors[0].width, 0.90, 0.05);
  ExpectCovers(doors[0].height, 2.05, 0.04);
  EXPECT_NEAR(doors[0].centre.x(), kW, 0.02);
  EXPECT_NEAR(doors[0].centre.y(), 1.65, 0.05);
  EXPECT_NE(doors[0].width.basis.find("both sides"), std::string::npos) << doors[0].width.basis;
}

TEST(Doors, ALeafInARevealAndAnOpeningOntoTheNextRoom) {
  const auto doors = Doors({{0.8, 1.6, 0.0, 2.0, -0.10}, {3.0, 4.0, 0.0, 2.1, -0.9}});
  // The opening shows the next room's far wall 0.9 m away: beyond what a wall's points are read
  // from, so its cells are empty; what the test holds is the reveal's leaf.
  ASSERT_GE(doors.size(), 1u);
  EXPECT_EQ(doors[0].kind, "leaf");
  ExpectCovers(doors[0].width, 0.80, 0.05);
  const auto opening = Doors({{3.0, 4.0, 0.0, 2.1, -0.45}});
  ASSERT_EQ(opening.size(), 1u);
  EXPECT_EQ(opening[0].kind, "opening");
  ExpectCovers(opening[0].width, 1.00, 0.05);
  ExpectCovers(opening[0].height, 2.10, 0.04);
}

TEST(Doors, AWallSeenTo160cmGivesALowerBoundOnTheHeight) {
  const auto doors = Doors({{2.0, 2.85, 0.0, 1.6, 0.035}}, 1.6);
  ASSERT_EQ(doors.size(), 1u);
  ExpectCovers(doors[0].width, 0.85, 0.05);
  EXPECT_TRUE(std::isnan(doors[0].height.hi95)) << "a lower bound, not a measurement";
  EXPECT_LE(doors[0].height.lo95, 1.6);
  EXPECT_NE(doors[0].height.basis.find("at least"), std::string::npos) << doors[0].height.basis;
  EXPECT_TRUE(Doors({{2.0, 2.85, 0.0, 1.2, 0.035}}, 1.2).empty()) << "a wall seen to 1.2 m cannot tell a door from a cabinet";
}

TEST(Doors, CabinetsWindowsPostersNichesAndWideRecessesAreNotDoors) {
  EXPECT_TRUE(Doors({{1.0, 1.8, 0.0, 0.9, 0.40}}).empty()) << "a cabinet in front of the wall";
  EXPECT_TRUE(Doors({{1.0, 1.8, 0.0, 0.9, 0.05}}).empty()) << "a low panel on the wall";
  EXPECT_TRUE(Doors({{2.0, 3.2, 0.9, 2.1, -0.12}}).empty()) << "a window set into the wall";
  EXPECT_TRUE(Doors({{1.0, 1.7, 1.0, 1.8, 0.006}}).empty()) << "a poster";
  EXPECT_TRUE(Doors({{1.0, 1.3, 0.0, 2.6, -0.15}}).empty()) << "a niche 30 cm wide";
  EXPECT_TRUE(Doors({{0.8, 3.2, 0.0, 2.6, -0.15}}).empty()) << "a recess 2.4 m wide";
}
