// Gravity and floor alignment (issue #5) on generated rooms moved by random similarities, and
// the bad-input cases with their error kinds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "metricsfm/align.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/progress.hpp"
#include "support/synth_room.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
using test::AngleDeg;

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Points on an axis-aligned rectangle of the plane through `o` spanned by a and b.
void AddPatch(PointCloud& c, const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double step) {
  for (double s = 0; s <= a.norm(); s += step)
    for (double t = 0; t <= b.norm(); t += step)
      c.positions.push_back((o + s * a.normalized() + t * b.normalized()).cast<float>());
}

}  // namespace

class AlignTest : public ::testing::Test {
 protected:
  void SetUp() override { Progress::SetEnabled(false); }
};

TEST_F(AlignTest, CameraUpIsPerpendicularToTheLevelCameraAxesDespitePitch) {
  std::mt19937_64 rng(11);
  for (std::uint64_t seed : {1, 2, 3}) {
    const auto sim = test::RandomSimilarity(rng);
    const auto room = test::MakeSynthRoom(seed, 0.2, sim);
    const auto up = CameraUp(room.cameras);
    ASSERT_TRUE(up.has_value());
    // Pitch is 10-35 degrees down: the mean -y axis alone would be off by about that much.
    EXPECT_LT(AngleDeg(*up, room.true_up), 1.5) << "seed " << seed;
  }
  EXPECT_FALSE(CameraUp(Reconstruction{}).has_value());
}

TEST_F(AlignTest, GravityAndFloorOverTwelveRotatedScaledRooms) {
  std::mt19937_64 rng(5);
  std::vector<double> grav_cam, grav_planes, floor_cam, floor_planes;
  int planes_wrong = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const auto sim = test::RandomSimilarity(rng);
    const auto room = test::MakeSynthRoom(seed, 0.04, sim);
    const Alignment a = EstimateAlignment(room.cloud, &room.cameras, AlignOptions{}, "room");
    EXPECT_EQ(a.up_source, "cameras+planes");
    EXPECT_TRUE(a.floor_found) << "seed " << seed;
    grav_cam.push_back(AngleDeg(a.up_input, room.true_up));
    floor_cam.push_back(test::FloorError(room, a));
    EXPECT_NEAR(a.mean_camera_height / sim.scale, room.mean_camera_height, 0.01 * room.mean_camera_height);
    EXPECT_GT(a.confidence, 0.5);
    // The rotation takes the input up to +z and is a proper rotation.
    EXPECT_LT(AngleDeg(a.rotation * a.up_input, Eigen::Vector3d::UnitZ()), 1e-6);
    EXPECT_NEAR(a.rotation.determinant(), 1.0, 1e-9);

    const Alignment b = EstimateAlignment(room.cloud, nullptr, AlignOptions{}, "room");
    EXPECT_EQ(b.up_source, "planes");
    grav_planes.push_back(AngleDeg(b.up_input, room.true_up));
    // Without cameras a room whose height is close to its width can be taken on its side (seed 10
    // is one: the objects standing on the floor decide it).
    if (grav_planes.back() > 5) ++planes_wrong;
    floor_planes.push_back(test::FloorError(room, b));
    std::printf("seed %2d scale %8.3g  gravity %.3f deg (planes only %.3f)  floor %.3f %% (%.3f %%)  conf %.2f %.2f\n",
                static_cast<int>(seed), sim.scale, grav_cam.back(), grav_planes.back(), 100 * floor_cam.back(),
                100 * floor_planes.back(), a.confidence, b.confidence);
  }
  std::printf("median gravity error %.3f deg (planes only %.3f), median floor error %.3f %% (%.3f %%)\n",
              Median(grav_cam), Median(grav_planes), 100 * Median(floor_cam), 100 * Median(floor_planes));
  EXPECT_LE(Median(grav_cam), 0.5);
  EXPECT_LE(Median(floor_cam), 0.005);
  EXPECT_LE(Median(grav_planes), 0.5);
  EXPECT_LE(Median(floor_planes), 0.005);
  EXPECT_LE(*std::max_element(grav_cam.begin(), grav_cam.end()), 1.0);
  EXPECT_LE(*std::max_element(floor_cam.begin(), floor_cam.end()), 0.005);
  std::printf("planes only: %d of 12 rooms taken on their side\n", planes_wrong);
  EXPECT_EQ(planes_wrong, 0);
}

TEST_F(AlignTest, BadInputsGiveOneLineErrorsOfKindBadInput) {
  PointCloud empty;
  EXPECT_NE(test::ErrorMessage([&] { EstimateAlignment(empty, nullptr, {}, "e.ply"); }).find("e.ply: the point cloud is empty"),
            std::string::npos);

  PointCloud nan;
  nan.positions.assign(100, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_NE(test::ErrorMessage([&] { EstimateAlignment(nan, nullptr, {}, "n.ply"); }).find("none of the 100 points"),
            std::string::npos);

  PointCloud plane;
  AddPatch(plane, {0, 0, 0}, {3, 0, 0}, {0, 2, 0}, 0.02);
  const std::string single = test::ErrorMessage([&] { EstimateAlignment(plane, nullptr, {}, "p.ply"); });
  EXPECT_NE(single.find("p.ply: the cloud is a single plane"), std::string::npos) << single;

  // Four walls and no floor or ceiling, seen by upright cameras: nothing to put a floor on.
  PointCloud walls;
  AddPatch(walls, {0, 0, 0}, {4, 0, 0}, {0, 0, 2.5}, 0.03);
  AddPatch(walls, {0, 3, 0}, {4, 0, 0}, {0, 0, 2.5}, 0.03);
  AddPatch(walls, {0, 0, 0}, {0, 3, 0}, {0, 0, 2.5}, 0.03);
  AddPatch(walls, {4, 0, 0}, {0, 3, 0}, {0, 0, 2.5}, 0.03);
  std::mt19937_64 rng(3);
  const auto room = test::MakeSynthRoom(1, 0.5, test::Similarity{});
  const std::string none = test::ErrorMessage([&] { EstimateAlignment(walls, &room.cameras, {}, "w.ply"); });
  EXPECT_NE(none.find("w.ply: no horizontal plane found"), std::string::npos) << none;

  for (const std::string& m : {single, none}) EXPECT_EQ(m.find('\n'), std::string::npos);
}

// TUM's office: a plain floor seen only in small patches under a large desk top. Each patch is
// too small beside the desk to count as the lowest large support, so the desk is taken, with
// the wall below it and the patches under it; the finer analysis of what lies below finds the
// floor as the lowest level its patches share.
TEST_F(AlignTest, FloorSeenInSmallPatchesUnderADeskTopIsFoundBelowIt) {
  PointCloud c;
  AddPatch(c, {0, 0, 0.74}, {3, 0, 0}, {0, 1.5, 0}, 0.01);  // desk top
  AddPatch(c, {0, 1.6, 0}, {3, 0, 0}, {0, 0, 2.5}, 0.01);   // wall behind it, down to the floor
  AddPatch(c, {3.1, -2, 0}, {0, 3.6, 0}, {0, 0, 2.5}, 0.01);  // side wall
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) AddPatch(c, {0.1 + 0.7 * i, -1.8 + 0.5 * j, 0}, {0.3, 0, 0}, {0, 0.3, 0}, 0.01);
  const auto room = test::MakeSynthRoom(1, 0.5, test::Similarity{});
  AlignOptions coarse_only;
  coarse_only.finer_floor_voxel_factor = 0;
  const Alignment desk = EstimateAlignment(c, &room.cameras, coarse_only, "desk");
  EXPECT_NEAR(desk.floor_offset, 0.74, 0.02) << "the patches alone should not make a large support";
  EXPECT_FALSE(desk.floor_found);
  const Alignment a = EstimateAlignment(c, &room.cameras, {}, "desk");
  EXPECT_NEAR(a.floor_offset, 0.0, 0.01);
  EXPECT_GT(a.floor_share, 0.0);
  bool said = false;
  for (const auto& w : a.warnings) said |= w.find("finer plane analysis") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST_F(AlignTest, NaNPointsAreSkippedAndCounted) {
  std::mt19937_64 rng(8);
  const auto sim = test::RandomSimilarity(rng);
  auto room = test::MakeSynthRoom(4, 0.05, sim);
  const Alignment clean = EstimateAlignment(room.cloud, &room.cameras, {}, "room");
  for (std::size_t i = 0; i < room.cloud.size(); i += 50) room.cloud.positions[i].x() = std::numeric_limits<float>::quiet_NaN();
  const Alignment a = EstimateAlignment(room.cloud, &room.cameras, {}, "room");
  EXPECT_EQ(a.nonfinite_points, (room.cloud.size() + 49) / 50);
  ASSERT_FALSE(a.warnings.empty());
  EXPECT_NE(a.warnings[0].find("NaN"), std::string::npos);
  EXPECT_LT(AngleDeg(a.up_input, room.true_up), 0.5);
  EXPECT_LT(test::FloorError(room, a), 0.005);
  EXPECT_LT(AngleDeg(a.up_input, clean.up_input), 0.2);
}
