// Plane segmentation (issue #5): a generated room's floor, ceiling, walls and furniture tops;
// invariance to scale and rotation; the WS/aligned/ files; the PCL tutorial room scan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <random>

#include "metricsfm/align.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/pipeline/artifacts.hpp"
#include "metricsfm/segment.hpp"
#include "support/synth_room.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

class SegmentTest : public ::testing::Test {
 protected:
  void SetUp() override { Progress::SetEnabled(false); }
};

bool IsTopClass(FurnitureClass c) {
  switch (c) {
    case FurnitureClass::kDesk: case FurnitureClass::kTable: case FurnitureClass::kChair:
    case FurnitureClass::kOfficeChair: case FurnitureClass::kStool: case FurnitureClass::kSofa:
    case FurnitureClass::kBed: case FurnitureClass::kCounter: case FurnitureClass::kCoffeeTable:
      return true;
    default:
      return false;
  }
}

// Fraction of points of `a` whose label in `b` is the one most of their segment got.
double LabelAgreement(const std::vector<int>& a, const std::vector<int>& b, std::map<int, int>* mapping) {
  std::map<int, std::map<int, std::size_t>> votes;
  for (std::size_t i = 0; i < a.size(); ++i) ++votes[a[i]][b[i]];
  std::size_t same = 0;
  for (const auto& [la, m] : votes) {
    int best = -2;
    std::size_t n = 0;
    for (const auto& [lb, c] : m)
      if (c > n) n = c, best = lb;
    (*mapping)[la] = best;
    if ((la < 0) == (best < 0)) same += n;
  }
  return static_cast<double>(same) / static_cast<double>(a.size());
}

}  // namespace

// The room's scan (identity transform: metres) with its ceiling kept only inside one corner
// rectangle holding `share` of it.
PointCloud WithPartialCeiling(const test::SynthRoomInput& room, double share) {
  const double side = std::sqrt(share);
  return test::KeepCeilingInside(room.cloud, room.scene, Eigen::Vector2d::Constant(-1),
                                 {side * room.scene.width, side * room.scene.depth});
}

TEST_F(SegmentTest, ASparselyCapturedCeilingIsStillTheCeiling) {
  // A scan that caught a fifth of the ceiling: the layer is far below the floor's share, yet it is
  // the highest extensive level with nothing above it. With no ceiling at all, nothing is flagged
  // (the walls rise above every furniture top).
  for (std::uint64_t seed : {2, 5}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto room = test::MakeSynthRoom(seed, 0.03, test::Similarity{});
    const Segmentation seg = SegmentPlanes(WithPartialCeiling(room, 0.2), SegmentOptions{});
    ASSERT_TRUE(seg.ceiling_height.has_value());
    EXPECT_NEAR(*seg.ceiling_height, room.scene.ceiling, 0.01);
    for (const auto& s : seg.segments) {
      if (!s.is_ceiling) continue;
      EXPECT_GT(s.height, room.scene.ceiling - 0.03) << "n " << s.num_points << " area " << s.area;
    }
    SegmentOptions old_rule;
    old_rule.ceiling_min_sparse_area_ratio = 1.0;  // the share-of-the-floor rule alone misses it
    EXPECT_FALSE(SegmentPlanes(WithPartialCeiling(room, 0.2), old_rule).ceiling_height.has_value());
    const Segmentation none = SegmentPlanes(WithPartialCeiling(room, 0.0), SegmentOptions{});
    EXPECT_FALSE(none.ceiling_height.has_value()) << *none.ceiling_height;
    // A corner of it, a fifth of each side (4 % of the area), is still the ceiling (a plan span of
    // 0.3 of the floor's misses it in seed 5's room).
    const Segmentation corner = SegmentPlanes(WithPartialCeiling(room, 0.04), SegmentOptions{});
    ASSERT_TRUE(corner.ceiling_height.has_value());
    EXPECT_NEAR(*corner.ceiling_height, room.scene.ceiling, 0.01);
  }
}

TEST_F(SegmentTest, GeneratedRoomFloorCeilingWallsAndFurnitureTops) {
  const auto room = test::MakeSynthRoom(2, 0.02, test::Similarity{});
  const SynthScene& sc = room.scene;
  const Segmentation seg = SegmentPlanes(room.cloud, SegmentOptions{});
  ASSERT_EQ(seg.labels.size(), room.cloud.size());
  EXPECT_NEAR(seg.point_spacing, 0.02, 0.004);
  std::size_t labelled = 0;
  for (int l : seg.labels) labelled += l >= 0;
  EXPECT_GT(labelled, room.cloud.size() * 8 / 10);

  // Floor: the largest horizontal segment flagged as floor, at height 0.
  const PlaneSegment* floor = nullptr;
  for (const auto& s : seg.segments)
    if (s.kind == SegmentClass::kHorizontal && s.is_floor && (!floor || s.area > floor->area)) floor = &s;
  ASSERT_NE(floor, nullptr);
  EXPECT_GT(floor->area, 0.3 * sc.width * sc.depth);
  EXPECT_NEAR(floor->height, 0.0, 0.005);
  EXPECT_GT(floor->normal.z(), 0.999);
  ASSERT_TRUE(seg.ceiling_height.has_value());
  EXPECT_NEAR(*seg.ceiling_height, sc.ceiling, 0.005);

  // Walls: each of the four has a vertical segment on it facing into the room.
  const Eigen::Vector3d wall_n[4] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  const double wall_d[4] = {0, sc.width, 0, sc.depth};
  for (int w = 0; w < 4; ++w) {
    bool found = false;
    for (const auto& s : seg.segments) {
      if (s.kind != SegmentClass::kVertical || s.area < 1.0) continue;
      const double off = w < 2 ? s.centroid.x() : s.centroid.y();
      if (std::abs(off - wall_d[w]) < 0.02 && s.normal.dot(wall_n[w]) > 0.999) found = true;
    }
    EXPECT_TRUE(found) << "wall " << w;
  }

  // Furniture tops: a horizontal segment at each object's defining height, over its footprint.
  int objects = 0, found = 0;
  for (const auto& o : sc.objects) {
    if (!IsTopClass(o.cls)) continue;
    ++objects;
    for (const auto& s : seg.segments) {
      if (s.kind != SegmentClass::kHorizontal || s.is_floor) continue;
      const double d = (s.centroid.head<2>() - o.position.head<2>()).norm();
      if (std::abs(s.height - o.top_height) < 0.01 && d < 0.5) {
        ++found;
        break;
      }
    }
  }
  std::printf("%d of %d furniture tops found, %zu segments\n", found, objects, seg.segments.size());
  if (found < objects) {
    for (const auto& o : sc.objects)
      if (IsTopClass(o.cls)) std::printf("  object %s h %.3f at %.2f %.2f\n", FurnitureClassName(o.cls), o.top_height, o.position.x(), o.position.y());
    for (const auto& s : seg.segments)
      if (s.kind == SegmentClass::kHorizontal || (s.centroid.head<2>() - sc.objects[0].position.head<2>()).norm() < 1.0) std::printf("  segment %d %s h %.3f at %.2f %.2f area %.2f n %zu normal %.2f %.2f %.2f\n", s.id, SegmentClassName(s.kind), s.height, s.centroid.x(), s.centroid.y(), s.area, s.num_points, s.normal.x(), s.normal.y(), s.normal.z());
  }
  EXPECT_GE(objects, 3);
  EXPECT_GE(found, objects * 8 / 10);
}

TEST_F(SegmentTest, SameSegmentsAndRelativeHeightsAtAnyScaleAndRotation) {
  const auto truth = test::MakeSynthRoom(3, 0.04, test::Similarity{});
  std::mt19937_64 rng(21);
  std::vector<AlignedScene> runs;
  const double scales[3] = {0.01, 1, 100};
  for (double scale : scales) {
    test::Similarity sim = test::RandomSimilarity(rng);
    sim.scale = scale;
    sim.t *= scale / 1.0;
    const PointCloud input = test::Transform(truth.cloud, sim);
    runs.push_back(AlignAndSegment(input, nullptr, AlignOptions{}, SegmentOptions{}, "room"));
    const auto& r = runs.back();
    EXPECT_LT(test::AngleDeg(r.alignment.up_input, sim.R * Eigen::Vector3d::UnitZ()), 0.5) << "scale " << scale;
    EXPECT_NEAR(r.segmentation.point_spacing / scale, runs[0].segmentation.point_spacing / scales[0],
                0.02 * runs[0].segmentation.point_spacing / scales[0]);
    ASSERT_TRUE(r.segmentation.ceiling_height.has_value());
  }
  for (std::size_t k = 1; k < runs.size(); ++k) {
    std::map<int, int> mapping;
    const double agree = LabelAgreement(runs[0].segmentation.labels, runs[k].segmentation.labels, &mapping);
    std::printf("scale %g vs %g: %.2f %% of points in the same segment\n", scales[0], scales[k], 100 * agree);
    EXPECT_GE(agree, 0.95);
    if (agree < 0.95) {
      std::map<int, std::size_t> size, miss;
      for (std::size_t i = 0; i < runs[0].segmentation.labels.size(); ++i) {
        const int la = runs[0].segmentation.labels[i];
        ++size[la];
        if (runs[k].segmentation.labels[i] != mapping[la]) ++miss[la];
      }
      for (const auto& [l, m] : miss)
        if (m > 200) std::printf("  segment %d: %zu of %zu points elsewhere\n", l, m, size[l]);
    }
    std::map<int, int> back;
    LabelAgreement(runs[k].segmentation.labels, runs[0].segmentation.labels, &back);
    const double H0 = *runs[0].segmentation.ceiling_height, Hk = *runs[k].segmentation.ceiling_height;
    int compared = 0;
    double max_rel = 0;
    for (const auto& s : runs[0].segmentation.segments) {
      if (s.num_points < 300 || s.kind != SegmentClass::kHorizontal) continue;
      const int other = mapping[s.id];
      if (other < 0 || back[other] != s.id) continue;  // compare segments that match both ways
      const auto& t = runs[k].segmentation.segments[static_cast<std::size_t>(other)];
      EXPECT_EQ(t.kind, SegmentClass::kHorizontal);
      // Within 0.6 % of the room height (1.5 cm in 2.5 m): a thin slab (seat, table top) is cut into
      // its top and underside in one run and kept whole in another when the voxel grid falls
      // differently, which moves its height by half its thickness.
      EXPECT_NEAR(s.height / H0, t.height / Hk, 0.006) << "segment " << s.id;
      max_rel = std::max(max_rel, std::abs(s.height / H0 - t.height / Hk));
      ++compared;
    }
    EXPECT_GE(compared, 6);
    std::printf("  %d horizontal segments compared, largest difference %.4f of the floor-to-ceiling distance\n", compared, max_rel);
  }
}

TEST_F(SegmentTest, AlignedOutputsRoundTrip) {
  test::TempDir dir;
  std::mt19937_64 rng(4);
  const auto room = test::MakeSynthRoom(5, 0.06, test::RandomSimilarity(rng));
  const AlignedScene scene = AlignAndSegment(room.cloud, &room.cameras, {}, {}, "room");
  WriteAlignedScene(dir / "aligned", scene);
  for (const char* f : {"alignment.json", "segments.json", "segments.ply", "cloud.ply"})
    EXPECT_TRUE(fs::exists(dir / "aligned" / f)) << f;

  const Alignment a = ReadAlignmentJson(dir / "aligned" / "alignment.json");
  EXPECT_LT((a.rotation - scene.alignment.rotation).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(a.floor_offset, scene.alignment.floor_offset);
  EXPECT_EQ(a.up_source, "cameras+planes");
  EXPECT_EQ(a.points, room.cloud.size());
  EXPECT_TRUE(a.floor_found);
  EXPECT_EQ(a.vertical_lines, 0u) << "no images: no vertical_lines entry";
  // The image-edge figures survive the file too.
  Alignment with_lines = scene.alignment;
  with_lines.up_source = "cameras+lines";
  with_lines.vertical_lines = 321;
  with_lines.vertical_line_images = 17;
  with_lines.vertical_lines_sigma_deg = 0.05;
  with_lines.line_plane_angle_deg = 1.4;
  WriteAlignedOutputs(dir / "lines", with_lines, scene.cloud, scene.segmentation);
  const Alignment b = ReadAlignmentJson(dir / "lines" / "alignment.json");
  EXPECT_EQ(b.up_source, "cameras+lines");
  EXPECT_EQ(b.vertical_lines, 321u);
  EXPECT_EQ(b.vertical_line_images, 17u);
  EXPECT_DOUBLE_EQ(b.vertical_lines_sigma_deg, 0.05);
  EXPECT_DOUBLE_EQ(b.line_plane_angle_deg, 1.4);

  const auto segs = ReadSegmentsJson(dir / "aligned" / "segments.json");
  ASSERT_EQ(segs.size(), scene.segmentation.segments.size());
  for (std::size_t i = 0; i < segs.size(); ++i) {
    EXPECT_EQ(segs[i].id, scene.segmentation.segments[i].id);
    EXPECT_EQ(segs[i].kind, scene.segmentation.segments[i].kind);
    EXPECT_DOUBLE_EQ(segs[i].height, scene.segmentation.segments[i].height);
    EXPECT_EQ(segs[i].num_points, scene.segmentation.segments[i].num_points);
    EXPECT_EQ(segs[i].is_floor, scene.segmentation.segments[i].is_floor);
    EXPECT_DOUBLE_EQ(segs[i].side_cover, scene.segmentation.segments[i].side_cover);
  }
  EXPECT_TRUE(std::any_of(segs.begin(), segs.end(), [](const PlaneSegment& s) { return s.side_cover >= 0; }))
      << "the room's furniture tops carry their side cover";
  EXPECT_EQ(ReadCeilingHeight(dir / "aligned" / "segments.json"), scene.segmentation.ceiling_height);
  EXPECT_DOUBLE_EQ(ReadPointSpacing(dir / "aligned" / "segments.json"), scene.segmentation.point_spacing);

  const PointCloud ply = ReadPly(dir / "aligned" / "segments.ply");
  ASSERT_NE(ply.FindField("segment"), nullptr);
  ASSERT_NE(ply.FindField("class"), nullptr);
  EXPECT_TRUE(ply.has_colors());
  for (std::size_t i = 0; i < ply.size(); i += 97) {
    const int l = scene.segmentation.labels[i];
    EXPECT_EQ(ply.FindField("segment")->values[i], l);
    EXPECT_EQ(ply.FindField("class")->values[i], l < 0 ? -1 : static_cast<int>(segs[static_cast<std::size_t>(l)].kind));
  }
  const PointCloud cloud = ReadPly(dir / "aligned" / "cloud.ply");
  EXPECT_EQ(cloud.size(), room.cloud.size());
  EXPECT_TRUE(cloud.has_normals());
  EXPECT_NEAR(cloud.positions[0].z(), scene.cloud.positions[0].z(), 1e-4);

  std::ofstream(dir / "bad.json") << "{\"segments\": [{\"id\": 1}]}";
  EXPECT_NE(test::ErrorMessage([&] { ReadSegmentsJson(dir / "bad.json"); }).find("segment 0"), std::string::npos);
  std::ofstream(dir / "bad2.json") << "{\"rotation\": [[2,0,0],[0,1,0],[0,0,1]]}";
  EXPECT_NE(test::ErrorMessage([&] { ReadAlignmentJson(dir / "bad2.json"); }).find("not a rotation"), std::string::npos);
  EXPECT_NE(test::ErrorMessage([&] { ReadAlignmentJson(dir / "missing.json"); }).find("missing.json"), std::string::npos);
}

TEST_F(SegmentTest, PclRoomScanFloorCeilingWallsAndFurnitureTops) {
  METRICSFM_REQUIRE_SHARED_DATA(data, "pcl_room_scan");
  const PointCloud cloud = ReadPointCloud(data / "room_scan1.pcd");
  const AlignedScene s = AlignAndSegment(cloud, nullptr, {}, {}, "room_scan1.pcd");
  const Alignment& a = s.alignment;
  std::printf("up (%.4f %.4f %.4f), floor at z = %.3f, ceiling %.3f above it, confidence %.2f, %zu segments\n",
              a.up_input.x(), a.up_input.y(), a.up_input.z(), a.floor_offset,
              s.segmentation.ceiling_height.value_or(-1), a.confidence, s.segmentation.segments.size());
  for (const auto& g : s.segmentation.segments)
    if (g.area > 0.1 && g.num_points >= 300)
      std::printf("  %3d %-10s h %.3f  area %.2f  extent %.2f x %.2f  n %zu%s%s\n", g.id, SegmentClassName(g.kind),
                  g.height, g.area, g.extent.x(), g.extent.y(), g.num_points, g.is_floor ? " floor" : "",
                  g.is_ceiling ? " ceiling" : "");
  // The scan is metric with z up, floor near z = -1.27 and ceiling near +1.65 (README).
  EXPECT_LT(test::AngleDeg(a.up_input, Eigen::Vector3d::UnitZ()), 1.5);
  EXPECT_NEAR(a.floor_offset, -1.27, 0.03);
  EXPECT_TRUE(a.floor_found);
  ASSERT_TRUE(s.segmentation.ceiling_height.has_value());
  EXPECT_NEAR(*s.segmentation.ceiling_height, 2.92, 0.05);
  int floors = 0, ceilings = 0, walls = 0, tops = 0;
  for (const auto& g : s.segmentation.segments) {
    if (g.num_points < 300) continue;
    floors += g.is_floor && g.area > 5;
    ceilings += g.is_ceiling && g.area > 5;
    walls += g.kind == SegmentClass::kVertical && g.area > 3 && g.extent.y() > 1.5;
    // Furniture tops: level surfaces between seat and counter height.
    tops += g.kind == SegmentClass::kHorizontal && g.height > 0.35 && g.height < 1.2 && g.area > 0.2;
  }
  std::printf("found: %d floor, %d ceiling, %d wall and %d furniture-top segments\n", floors, ceilings, walls, tops);
  EXPECT_GE(floors, 1);
  EXPECT_GE(ceilings, 1);
  EXPECT_GE(walls, 3);
  EXPECT_GE(tops, 2);
}
