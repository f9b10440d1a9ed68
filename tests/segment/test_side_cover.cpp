// Side cover of horizontal tops (PlaneSegment::side_cover): a table or a chair stands on legs and
// is open below; a cabinet, a counter run or a sideboard is a box whose sides reach toward the floor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "metricsfm/progress.hpp"
#include "metricsfm/segment.hpp"
#include "support/synth_room.hpp"

using namespace metricsfm;

namespace {

constexpr float kSpacing = 0.02f;

// The surface of the axis-aligned box [lo, hi] sampled every kSpacing; the faces whose flag is
// false are left out (a face against a wall, a box's underside).
struct Faces {
  bool bottom = false, top = true, x0 = true, x1 = true, y0 = true, y1 = true;
};

void AddBox(PointCloud& c, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, Faces f = {}) {
  auto grid = [&](int axis, float at) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (float a = lo[u]; a <= hi[u] + 1e-4f; a += kSpacing)
      for (float b = lo[v]; b <= hi[v] + 1e-4f; b += kSpacing) {
        Eigen::Vector3f p;
        p[axis] = at;
        p[u] = a;
        p[v] = b;
        c.positions.push_back(p);
      }
  };
  if (f.x0) grid(0, lo.x());
  if (f.x1) grid(0, hi.x());
  if (f.y0) grid(1, lo.y());
  if (f.y1) grid(1, hi.y());
  if (f.bottom) grid(2, lo.z());
  if (f.top) grid(2, hi.z());
}

// A table top on four legs at (x, y) with its near corner there.
void AddTable(PointCloud& c, float x, float y, float len, float wid, float h) {
  AddBox(c, {x, y, h - 0.03f}, {x + len, y + wid, h}, {.bottom = true});
  for (float lx : {x + 0.04f, x + len - 0.08f})
    for (float ly : {y + 0.04f, y + wid - 0.08f}) AddBox(c, {lx, ly, 0}, {lx + 0.04f, ly + 0.04f, h - 0.03f}, {.top = false});
}

// A chair (seat, four legs, a backrest along the seat's y1 edge) with its near corner at (x, y).
void AddChair(PointCloud& c, float x, float y) {
  const float s = 0.44f, h = 0.46f;
  AddBox(c, {x, y, h - 0.04f}, {x + s, y + s, h}, {.bottom = true});
  for (float lx : {x, x + s - 0.03f})
    for (float ly : {y, y + s - 0.03f}) AddBox(c, {lx, ly, 0}, {lx + 0.03f, ly + 0.03f, h - 0.04f}, {.top = false});
  AddBox(c, {x, y + s - 0.03f, h}, {x + s, y + s, 0.92f});
}

// The segment whose centroid lies nearest (x, y, z) among the horizontal ones above the floor.
const PlaneSegment* TopNear(const Segmentation& seg, double x, double y, double z) {
  const PlaneSegment* best = nullptr;
  double best_d = 0.1;
  for (const auto& s : seg.segments) {
    if (s.kind != SegmentClass::kHorizontal || s.is_floor || s.is_ceiling) continue;
    const double d = std::abs(s.height - z) + 0.1 * (s.centroid.head<2>() - Eigen::Vector2d(x, y)).norm();
    if (d < best_d) best_d = d, best = &s;
  }
  return best;
}

class SideCover : public ::testing::Test {
 protected:
  void SetUp() override { Progress::SetEnabled(false); }
};

}  // namespace

// A 4 x 4 m floor with one wall; a table with a chair pushed under it, and a cabinet against the
// wall (its back is the wall, so only its front and ends say what it is).
TEST_F(SideCover, ATableOnLegsIsOpenACabinetIsClosed) {
  PointCloud c;
  AddBox(c, {0, 0, 0}, {4, 4, 0}, {.top = true, .x0 = false, .x1 = false, .y0 = false, .y1 = false});
  AddBox(c, {0, 4, 0}, {4, 4, 2.5f}, {.top = false, .x0 = false, .x1 = false, .y0 = true, .y1 = false});
  AddTable(c, 1.0f, 1.0f, 1.2f, 0.8f, 0.74f);
  AddChair(c, 1.3f, 0.85f);  // its seat reaches 0.29 m under the table's near edge
  AddBox(c, {2.8f, 3.55f, 0}, {3.6f, 4.0f, 0.80f}, {.y1 = false});

  const Segmentation seg = SegmentPlanes(c, SegmentOptions{});
  const PlaneSegment* table = TopNear(seg, 1.6, 1.4, 0.74);
  const PlaneSegment* cabinet = TopNear(seg, 3.2, 3.78, 0.80);
  const PlaneSegment* chair = TopNear(seg, 1.52, 1.07, 0.46);
  ASSERT_NE(table, nullptr);
  ASSERT_NE(cabinet, nullptr);
  std::printf("side cover: table %.2f, cabinet %.2f, chair %.2f\n", table->side_cover, cabinet->side_cover,
              chair ? chair->side_cover : -2.0);
  EXPECT_GE(table->side_cover, 0.0);
  EXPECT_LT(table->side_cover, 0.35);
  EXPECT_GT(cabinet->side_cover, 0.8);
  if (chair) {
    EXPECT_LT(chair->side_cover, 0.35);
  }

  // Without the measurement every top is unknown.
  SegmentOptions off;
  off.measure_side_cover = false;
  for (const auto& s : SegmentPlanes(c, off).segments) EXPECT_EQ(s.side_cover, -1.0);
}

// The generated rooms' scans: tops of tables, desks and chairs read open, the tops of cabinets,
// counters and sideboards mostly closed.
TEST_F(SideCover, GeneratedRoomsTablesAndChairsOpenBoxesClosed) {
  int open = 0, open_closed = 0, box = 0, box_closed = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const auto room = test::MakeSynthRoom(seed, 0.02, test::Similarity{});
    const Segmentation seg = SegmentPlanes(room.cloud, SegmentOptions{});
    for (const auto& o : room.scene.objects) {
      const bool is_open = o.cls == FurnitureClass::kDesk || o.cls == FurnitureClass::kTable ||
                           o.cls == FurnitureClass::kChair || o.cls == FurnitureClass::kOfficeChair ||
                           o.cls == FurnitureClass::kStool;
      const bool is_box = o.cls == FurnitureClass::kCabinet || o.cls == FurnitureClass::kCounter ||
                          o.cls == FurnitureClass::kSideboard;
      if (!is_open && !is_box) continue;
      const PlaneSegment* s = TopNear(seg, o.position.x(), o.position.y(), o.top_height);
      if (!s || std::abs(s->height - o.top_height) > 0.01 || s->side_cover < 0) continue;
      std::printf("seed %d %s h %.2f: side cover %.2f\n", static_cast<int>(seed), FurnitureClassName(o.cls),
                  o.top_height, s->side_cover);
      (is_open ? open : box) += 1;
      (is_open ? open_closed : box_closed) += s->side_cover >= 0.35;
    }
  }
  std::printf("open tops %d (%d at >= 0.35), box tops %d (%d at >= 0.35)\n", open, open_closed, box, box_closed);
  ASSERT_GE(open, 10);
  ASSERT_GE(box, 3);
  EXPECT_LE(open_closed, open / 10);
  EXPECT_GE(2 * box_closed, box);
}
