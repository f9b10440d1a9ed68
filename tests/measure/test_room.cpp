// Room measurements on labelled clouds of known rooms: a box turned about the vertical, with
// furniture, sensor noise, a wall seen through a doorway, a missing wall, a wall seen in part.
#include <gtest/gtest.h>

#include <cmath>

#include "metricsfm/error.hpp"
#include "expect_covers.hpp"
#include "room_builder.hpp"
#include "metricsfm/measure.hpp"

using namespace metricsfm;
using metricsfm::test::ExpectCovers;
using metricsfm::test::RoomBuilder;

namespace {

// A W x L x H box room: floor, ceiling, four walls (which ones: `walls`), a wardrobe side and a table.
RoomBuilder BoxRoom(double w, double l, double h, double yaw, const std::vector<bool>& walls = {true, true, true, true},
                    bool ceiling = true) {
  RoomBuilder b;
  b.yaw = yaw;
  b.Horizontal(b.AddSegment(SegmentClass::kHorizontal, true), 0, w, 0, l, 0);
  if (ceiling) b.Horizontal(b.AddSegment(SegmentClass::kHorizontal, false, true), 0, w, 0, l, h);
  if (walls[0]) b.Vertical(b.AddSegment(SegmentClass::kVertical), 0, 0, w, 0, 0, h);  // v = 0
  if (walls[1]) b.Vertical(b.AddSegment(SegmentClass::kVertical), w, 0, w, l, 0, h);  // u = w
  if (walls[2]) b.Vertical(b.AddSegment(SegmentClass::kVertical), w, l, 0, l, 0, h);  // v = l
  if (walls[3]) b.Vertical(b.AddSegment(SegmentClass::kVertical), 0, l, 0, 0, 0, h);  // u = 0
  b.Vertical(b.AddSegment(SegmentClass::kVertical), 1.0, 1.0, 1.6, 1.0, 0, 1.9);      // a wardrobe's side
  b.Horizontal(b.AddSegment(SegmentClass::kHorizontal), 2.0, 3.0, 2.0, 2.8, 0.74);    // a table top
  b.in.scale_rel_sigma = 0.02;
  return b;
}

}  // namespace

TEST(MeasureRoom, ABoxTurnedAboutTheVerticalWithFurniture) {
  for (double yaw_deg : {0.0, 30.0, 77.0}) {
    SCOPED_TRACE(yaw_deg);
    const RoomBuilder b = BoxRoom(4.0, 5.5, 2.6, yaw_deg * M_PI / 180);
    const RoomMeasurements r = MeasureRoom(b.in);
    ExpectCovers(r.width, 4.0, 0.03);
    ExpectCovers(r.length, 5.5, 0.03);
    ExpectCovers(r.ceiling_height, 2.6, 0.02);
    ExpectCovers(r.floor_area, 22.0, 0.25);
    // The interval is the scale's 2 % (95 %: +-3.9 %) with the walls' 1 cm: neither more nor less.
    EXPECT_NEAR((r.length.hi95 - r.length.lo95) / 2, 1.96 * std::hypot(5.5 * 0.02, std::sqrt(2) * 0.01), 0.01);
    EXPECT_TRUE(r.outline_complete);
    ASSERT_EQ(r.outline.size(), 4u);
    ASSERT_EQ(r.walls.size(), 4u);
    for (const auto& w : r.walls) EXPECT_TRUE(w.seen) << "segment " << w.segment;
    // Corners: the box's, in the model's frame.
    const Eigen::Vector2d corner = b.origin;
    double best = 1e9;
    for (const auto& p : r.outline) best = std::min(best, (p - corner).norm());
    EXPECT_LT(best, 0.03);
    EXPECT_TRUE(r.warnings.empty());
  }
}

TEST(MeasureRoom, AWallSeenThroughADoorwayIsNotTheRoomsBound) {
  RoomBuilder b = BoxRoom(4.0, 5.5, 2.6, 0.4);
  b.Vertical(b.AddSegment(SegmentClass::kVertical), 4.0 + 1.5, 1.0, 4.0 + 1.5, 3.0, 0, 2.2);  // the hall's far wall
  const RoomMeasurements r = MeasureRoom(b.in);
  ExpectCovers(r.width, 4.0, 0.03);
}

TEST(MeasureRoom, AMissingWallGivesALowerBoundAndAPartialOutline) {
  RoomBuilder b = BoxRoom(4.0, 5.5, 2.6, 0.2, {true, true, false, true}, false);
  const RoomMeasurements r = MeasureRoom(b.in);
  ExpectCovers(r.width, 4.0, 0.03);
  ASSERT_TRUE(r.length.known());
  EXPECT_NEAR(r.length.value, 5.5, 0.05) << "the floor's extent";
  EXPECT_TRUE(std::isnan(r.length.hi95)) << "a lower bound has no upper end";
  EXPECT_NE(r.length.basis.find("at least"), std::string::npos) << r.length.basis;
  EXPECT_FALSE(r.outline_complete);
  EXPECT_FALSE(r.ceiling_height.known());
  EXPECT_NE(r.ceiling_height.basis.find("not seen"), std::string::npos);
  EXPECT_NE(r.floor_area.basis.find("at least"), std::string::npos) << r.floor_area.basis;
  EXPECT_FALSE(r.warnings.empty());
}

TEST(MeasureRoom, AWallSeenInPartIsFlaggedExtrapolated) {
  RoomBuilder b = BoxRoom(4.0, 5.5, 2.6, 0.0, {true, true, true, false});
  b.Vertical(b.AddSegment(SegmentClass::kVertical), 0, 0.2, 0, 2.4, 0, 2.6);  // the wall at u = 0, seen 40 %
  const RoomMeasurements r = MeasureRoom(b.in);
  ExpectCovers(r.width, 4.0, 0.03);
  int extrapolated = 0;
  for (const auto& w : r.walls) extrapolated += !w.seen;
  EXPECT_EQ(extrapolated, 1);
  EXPECT_NE(r.width.basis.find("extrapolated"), std::string::npos) << r.width.basis;
}

TEST(MeasureRoom, NoWallsNoFloorIsUnknownNotZero) {
  RoomInputs in;
  PlaneSegment s;
  in.segments.push_back(s);
  for (int i = 0; i < 50; ++i) {
    in.points.emplace_back(static_cast<float>(i) * 0.01f, 0.f, 0.5f);
    in.labels.push_back(0);
  }
  const RoomMeasurements r = MeasureRoom(in);
  EXPECT_FALSE(r.width.known());
  EXPECT_FALSE(r.floor_area.known());
  EXPECT_NE(r.width.basis.find("unknown"), std::string::npos);
  in.labels.pop_back();
  EXPECT_THROW(MeasureRoom(in), Error);
}

TEST(MeasureRoom, AFloorReachingPastAWallWidensTheIntervalAndWarns) {
  RoomBuilder b = BoxRoom(4.0, 5.5, 2.6, 0.0);
  b.Horizontal(0, 4.05, 4.8, 1.0, 3.0, 0);  // floor points 0.8 m past the wall at u = 4 (a drifted, doubled floor)
  const RoomMeasurements r = MeasureRoom(b.in);
  ASSERT_TRUE(r.width.known());
  const double half = (r.width.hi95 - r.width.lo95) / 2;
  EXPECT_GT(half, 1.96 * 0.45) << "the 0.5 m overshoot (past the 0.3 m allowance) is in the error";
  EXPECT_NE(r.width.basis.find("past a wall"), std::string::npos) << r.width.basis;
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("contradicts itself"), std::string::npos) << r.warnings.front();
  const RoomMeasurements clean = MeasureRoom(BoxRoom(4.0, 5.5, 2.6, 0.0).in);
  EXPECT_LT((clean.width.hi95 - clean.width.lo95) / 2, 0.2) << "without it the interval is the scale's";
}

namespace {

// An L: the 6 x 5 m rectangle less its 2 x 2 m corner at u > 4, v > 3 (a chimney breast, a
// bathroom built into a bedroom's corner), with a table and a chair's seat.
RoomBuilder LRoom(double yaw, bool ceiling) {
  RoomBuilder b;
  b.yaw = yaw;
  const int floor = b.AddSegment(SegmentClass::kHorizontal, true);
  b.Horizontal(floor, 0, 6, 0, 3, 0);
  b.Horizontal(floor, 0, 4, 3.05, 5, 0);
  if (ceiling) {
    const int c = b.AddSegment(SegmentClass::kHorizontal, false, true);
    b.Horizontal(c, 0, 6, 0, 3, 2.5);
    b.Horizontal(c, 0, 4, 3.05, 5, 2.5);
  }
  const double corners[7][2] = {{0, 0}, {6, 0}, {6, 3}, {4, 3}, {4, 5}, {0, 5}, {0, 0}};
  for (int k = 0; k < 6; ++k)
    b.Vertical(b.AddSegment(SegmentClass::kVertical), corners[k][0], corners[k][1], corners[k + 1][0], corners[k + 1][1], 0, 2.5);
  b.Horizontal(b.AddSegment(SegmentClass::kHorizontal), 1.0, 2.2, 1.0, 1.8, 0.74);
  b.Horizontal(b.AddSegment(SegmentClass::kHorizontal), 2.5, 2.95, 1.0, 1.45, 0.46);
  b.in.scale_rel_sigma = 0.02;
  return b;
}

}  // namespace

TEST(MeasureRoom, AnLShapedRoomHasSixSidesAndItsOwnArea) {
  for (double yaw_deg : {0.0, 23.0}) {
    for (bool ceiling : {false, true}) {
      SCOPED_TRACE(std::to_string(yaw_deg) + (ceiling ? " with its ceiling" : " without a ceiling"));
      const RoomBuilder b = LRoom(yaw_deg * M_PI / 180, ceiling);
      const RoomMeasurements r = MeasureRoom(b.in);
      ASSERT_EQ(r.outline.size(), 6u) << "the corner the walls close off is cut away";
      EXPECT_TRUE(r.outline_complete);
      ASSERT_EQ(r.walls.size(), 6u);
      ExpectCovers(r.width, 5.0, 0.03);
      ExpectCovers(r.length, 6.0, 0.03);
      ExpectCovers(r.floor_area, 26.0, 0.3);
      EXPECT_NE(r.floor_area.basis.find("6 walls"), std::string::npos) << r.floor_area.basis;
      // The sides in order, each with its wall, all seen: 6, 3, 2, 2, 4, 5 m from some corner on.
      std::vector<double> lengths;
      for (const auto& w : r.walls) {
        lengths.push_back(w.length);
        EXPECT_TRUE(w.seen) << w.segment;
        EXPECT_NEAR(w.normal.dot(0.5 * (w.from + w.to)), w.offset, 1e-9);
      }
      std::sort(lengths.begin(), lengths.end());
      const double expected[6] = {2, 2, 3, 4, 5, 6};
      for (int k = 0; k < 6; ++k) EXPECT_NEAR(lengths[static_cast<std::size_t>(k)], expected[k], 0.05);
      // Counter-clockwise: the room on the left of every side, so every inward normal points at the room's floor.
      double twice = 0;
      for (std::size_t k = 0; k < 6; ++k) {
        const auto& p = r.outline[k];
        const auto& q = r.outline[(k + 1) % 6];
        twice += p.x() * q.y() - q.x() * p.y();
      }
      EXPECT_NEAR(twice / 2, 26.0, 0.3);
    }
  }
}

TEST(MeasureRoom, AnUnseenCornerBehindATallShelfStaysInTheRoom) {
  // The floor of the corner u > 3, v > 4 is hidden (nothing of it in the cloud); a tall shelf's
  // front stands across it at v = 4.4 but nothing closes the corner off along u = 3: the outline
  // stays the rectangle.
  RoomBuilder b;
  const int floor = b.AddSegment(SegmentClass::kHorizontal, true);
  b.Horizontal(floor, 0, 4, 0, 4, 0);
  b.Horizontal(floor, 0, 3, 4.05, 5.5, 0);
  const double corners[5][2] = {{0, 0}, {4, 0}, {4, 5.5}, {0, 5.5}, {0, 0}};
  for (int k = 0; k < 4; ++k)
    b.Vertical(b.AddSegment(SegmentClass::kVertical), corners[k][0], corners[k][1], corners[k + 1][0], corners[k + 1][1], 0, 2.6);
  b.Vertical(b.AddSegment(SegmentClass::kVertical), 2.8, 4.4, 4.0, 4.4, 0, 2.0);  // the shelf's front
  b.in.scale_rel_sigma = 0.02;
  const RoomMeasurements r = MeasureRoom(b.in);
  EXPECT_EQ(r.outline.size(), 4u);
  EXPECT_EQ(r.walls.size(), 4u);
  ExpectCovers(r.floor_area, 22.0, 0.25);

  // Where walls do close it off on both sides it meets the room, it is cut away.
  b.Vertical(b.AddSegment(SegmentClass::kVertical), 3.0, 4.4, 3.0, 5.5, 0, 2.6);
  const RoomMeasurements cut = MeasureRoom(b.in);
  EXPECT_EQ(cut.outline.size(), 6u);
  ExpectCovers(cut.floor_area, 22.0 - 1.0 * 1.1, 0.3);
}
