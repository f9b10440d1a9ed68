// Room outlines with walls at an angle to both of the room's axes: a corner cut off across it, a
// wall not square to the others, and the tall things standing at an angle that are not walls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "expect_covers.hpp"
#include "metricsfm/geometry/plane_analysis.hpp"
#include "metricsfm/measure.hpp"
#include "room_builder.hpp"

using namespace metricsfm;
using metricsfm::test::ExpectCovers;
using metricsfm::test::RoomBuilder;

namespace {

// A 5 x 6 m room whose corner (5, 6) is cut off by a wall from (3.8, 6) to (5, 4.2) (1.2 and 1.8 m
// legs: 33.7 degrees from the u axis), with a table; the floor and ceiling stop at the cut.
constexpr double kCutU = 3.8, kCutV = 4.2;
bool InFront(double u, double v) { return (6 - kCutV) * (u - kCutU) + (5 - kCutU) * (v - 6) < -0.03; }

// `merged`: the cut and the wall u = 5 are one segment, as region growing gives them when the
// normals turn little from one voxel to the next round the shallow corner between them.
RoomBuilder ChamferedRoom(double yaw, bool ceiling, bool merged = false) {
  RoomBuilder b;
  b.yaw = yaw;
  b.HorizontalWhere(b.AddSegment(SegmentClass::kHorizontal, true), 0, 5, 0, 6, 0, InFront);
  if (ceiling) b.HorizontalWhere(b.AddSegment(SegmentClass::kHorizontal, false, true), 0, 5, 0, 6, 2.6, InFront);
  const double corners[6][2] = {{0, 0}, {5, 0}, {5, kCutV}, {kCutU, 6}, {0, 6}, {0, 0}};
  int label = -1;
  for (int k = 0; k < 5; ++k) {
    if (!merged || k != 2) label = b.AddSegment(SegmentClass::kVertical);
    b.Vertical(label, corners[k][0], corners[k][1], corners[k + 1][0], corners[k + 1][1], 0, 2.6);
  }
  b.Horizontal(b.AddSegment(SegmentClass::kHorizontal), 1.0, 2.2, 1.0, 1.8, 0.74);
  b.in.scale_rel_sigma = 0.02;
  return b;
}

}  // namespace

TEST(MeasureOblique, ACornerCutOffAcrossItGivesAFiveSidedOutline) {
  const double area = 30 - 0.5 * (5 - kCutU) * (6 - kCutV), cut = std::hypot(5 - kCutU, 6 - kCutV);
  for (double yaw_deg : {0.0, 23.0, -61.0}) {
    for (int variant = 0; variant < 3; ++variant) {
      const bool ceiling = variant > 0, merged = variant == 2;
      SCOPED_TRACE(std::to_string(yaw_deg) + (ceiling ? " with its ceiling" : " without a ceiling") +
                   (merged ? ", the cut in the wall's segment" : ""));
      const RoomBuilder b = ChamferedRoom(yaw_deg * M_PI / 180, ceiling, merged);
      const RoomMeasurements r = MeasureRoom(b.in);
      // The axes are the four square walls', not pulled round by the one across the corner.
      EXPECT_NEAR(std::remainder(r.axis_deg - yaw_deg, 90.0), 0.0, 0.3);
      ASSERT_EQ(r.outline.size(), 5u);
      EXPECT_TRUE(r.outline_complete);
      ASSERT_EQ(r.walls.size(), 5u);
      ExpectCovers(r.width, 5.0, 0.03);
      ExpectCovers(r.length, 6.0, 0.03);
      ExpectCovers(r.floor_area, area, 0.3);
      EXPECT_NE(r.floor_area.basis.find("5 walls"), std::string::npos) << r.floor_area.basis;
      EXPECT_NE(r.floor_area.basis.find("1 of them at an angle"), std::string::npos) << r.floor_area.basis;
      EXPECT_NEAR(geometry::PolygonArea(r.outline), area, 0.3) << "counter-clockwise, the cut's triangle away";
      std::vector<double> lengths;
      for (const auto& w : r.walls) {
        lengths.push_back(w.length);
        EXPECT_NEAR(w.normal.dot(0.5 * (w.from + w.to)), w.offset, 1e-9);
        // Every inward normal points at the floor's middle.
        const Eigen::Vector2d mid = b.origin + Eigen::Vector2d(std::cos(b.yaw) * 2.5 - std::sin(b.yaw) * 3,
                                                               std::sin(b.yaw) * 2.5 + std::cos(b.yaw) * 3);
        EXPECT_GT(w.normal.dot(mid) - w.offset, 1.0) << w.segment;
      }
      std::sort(lengths.begin(), lengths.end());
      const double expected[5] = {cut, kCutU, kCutV, 5, 6};
      std::vector<double> sorted(expected, expected + 5);
      std::sort(sorted.begin(), sorted.end());
      for (int k = 0; k < 5; ++k) EXPECT_NEAR(lengths[static_cast<std::size_t>(k)], sorted[static_cast<std::size_t>(k)], 0.06);
    }
  }
}

TEST(MeasureOblique, AWallNotSquareToTheOthersReplacesTheFloorsExtent) {
  // A trapezoid: the side u = 5 runs from (4.5, 0) to (6.1, 6), 14.9 degrees off the v axis.
  RoomBuilder b;
  b.yaw = 0.4;
  auto inside = [](double u, double v) { return u < 4.5 + 1.6 * v / 6 - 0.03; };
  b.HorizontalWhere(b.AddSegment(SegmentClass::kHorizontal, true), 0, 6.1, 0, 6, 0, inside);
  const double corners[5][2] = {{0, 0}, {4.5, 0}, {6.1, 6}, {0, 6}, {0, 0}};
  for (int k = 0; k < 4; ++k)
    b.Vertical(b.AddSegment(SegmentClass::kVertical), corners[k][0], corners[k][1], corners[k + 1][0], corners[k + 1][1], 0, 2.6);
  b.in.scale_rel_sigma = 0.02;
  const RoomMeasurements r = MeasureRoom(b.in);
  ASSERT_EQ(r.outline.size(), 4u);
  EXPECT_TRUE(r.outline_complete);
  EXPECT_EQ(r.walls.size(), 4u);
  ExpectCovers(r.floor_area, (4.5 + 6.1) / 2 * 6, 0.4);
  EXPECT_NE(r.floor_area.basis.find("1 of them at an angle"), std::string::npos) << r.floor_area.basis;
  EXPECT_NEAR(geometry::PolygonArea(r.outline), (4.5 + 6.1) / 2 * 6, 0.4);
}

TEST(MeasureOblique, TallThingsAtAnAngleWithTheRoomBehindThemCutNothing) {
  // A wardrobe turned across the room's middle and a tall shelf across a corner whose floor shows
  // behind it: both reach above any table, but the room goes on behind them.
  RoomBuilder b;
  b.Horizontal(b.AddSegment(SegmentClass::kHorizontal, true), 0, 5, 0, 6, 0);
  const double corners[5][2] = {{0, 0}, {5, 0}, {5, 6}, {0, 6}, {0, 0}};
  for (int k = 0; k < 4; ++k)
    b.Vertical(b.AddSegment(SegmentClass::kVertical), corners[k][0], corners[k][1], corners[k + 1][0], corners[k + 1][1], 0, 2.6);
  b.Vertical(b.AddSegment(SegmentClass::kVertical), 1.5, 2.5, 2.6, 3.4, 0, 2.0);   // the wardrobe's front
  b.Vertical(b.AddSegment(SegmentClass::kVertical), 3.8, 6.0, 5.0, 4.6, 0, 2.0);   // the shelf across the corner
  b.in.scale_rel_sigma = 0.02;
  const RoomMeasurements r = MeasureRoom(b.in);
  EXPECT_EQ(r.outline.size(), 4u);
  EXPECT_EQ(r.walls.size(), 4u);
  ExpectCovers(r.floor_area, 30.0, 0.3);
}

TEST(MeasureOblique, AShortPieceAcrossAnUnseenCornerDoesNotCloseItOff) {
  // The corner behind the line from (3, 6) to (5, 3.6) was not seen (no floor there); a tall
  // cabinet's side stands on that line over 0.9 m of its 3.1: nothing closes the rest of it.
  RoomBuilder b;
  b.HorizontalWhere(b.AddSegment(SegmentClass::kHorizontal, true), 0, 5, 0, 6, 0,
                    [](double u, double v) { return 2.4 * (u - 3) + 2 * (v - 6) < -0.05; });
  const double corners[5][2] = {{0, 0}, {5, 0}, {5, 6}, {0, 6}, {0, 0}};
  for (int k = 0; k < 4; ++k)
    b.Vertical(b.AddSegment(SegmentClass::kVertical), corners[k][0], corners[k][1], corners[k + 1][0], corners[k + 1][1], 0, 2.6);
  b.Vertical(b.AddSegment(SegmentClass::kVertical), 3.6, 5.28, 4.3, 4.44, 0, 2.0);
  b.in.scale_rel_sigma = 0.02;
  const RoomMeasurements r = MeasureRoom(b.in);
  EXPECT_EQ(r.outline.size(), 4u);
  ExpectCovers(r.floor_area, 30.0, 0.3);
}
