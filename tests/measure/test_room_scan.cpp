// Room measurements on generated rooms' scans, aligned and segmented by the production stages:
// the rectangle, the L (a full-height block in one corner) and the chamfer (a wall across a corner)
// against the generator's outline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "expect_covers.hpp"
#include "metricsfm/measure.hpp"
#include "support/metric_case.hpp"

using namespace metricsfm;
using metricsfm::test::ExpectCovers;

namespace {

RoomMeasurements MeasureScan(const test::MetricCase& c) {
  RoomInputs in;
  in.points = c.aligned.cloud.positions;
  in.labels = c.aligned.segmentation.labels;
  in.segments = c.aligned.segmentation.segments;
  in.scale_rel_sigma = 0.01;
  return MeasureRoom(in);
}

std::vector<double> SideLengths(const std::vector<Eigen::Vector2d>& poly) {
  std::vector<double> out;
  for (std::size_t k = 0; k < poly.size(); ++k) out.push_back((poly[(k + 1) % poly.size()] - poly[k]).norm());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(MeasureRoomScan, LShapedChamferedAndRectangularRoomsGiveTheirOwnOutlines) {
  for (std::uint64_t seed : {2, 4, 5, 6, 9}) {  // 4 and 6: region growing runs round the chamfer's corner
    for (RoomShape shape : {RoomShape::kL, RoomShape::kRectangle, RoomShape::kChamfer}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " " + RoomShapeName(shape));
      SynthConfig cfg = SynthPreset("demo");
      cfg.seed = seed;
      cfg.room_shape = shape;
      const test::MetricCase c = test::MakeMetricCase(cfg, 0.04, Similarity{});
      const RoomMeasurements r = MeasureScan(c);
      const std::vector<double> truth = SideLengths(c.scene.outline), measured = SideLengths(r.outline);
      ASSERT_EQ(measured.size(), truth.size());
      EXPECT_TRUE(r.outline_complete);
      for (std::size_t k = 0; k < truth.size(); ++k) EXPECT_NEAR(measured[k], truth[k], 0.05) << "side " << k;
      double area = 0;
      for (std::size_t k = 0; k < c.scene.outline.size(); ++k) {
        const auto &p = c.scene.outline[k], &q = c.scene.outline[(k + 1) % c.scene.outline.size()];
        area += (p.x() * q.y() - q.x() * p.y()) / 2;
      }
      ExpectCovers(r.floor_area, area, 0.03 * area);
      ExpectCovers(r.width, std::min(c.scene.width, c.scene.depth), 0.05);
      ExpectCovers(r.length, std::max(c.scene.width, c.scene.depth), 0.05);
    }
  }
}
