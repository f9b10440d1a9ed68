#include <gtest/gtest.h>

#include <map>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <set>

#include "metricsfm/error.hpp"
#include "metricsfm/geometry/plane_analysis.hpp"
#include "metricsfm/io.hpp"
#include "metricsfm/pipeline/sparse_stage.hpp"
#include "metricsfm/synth.hpp"
#include "support/similarity_fit.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

SynthConfig Tiny(std::uint64_t seed) {
  SynthConfig c = SynthPreset("demo");
  c.seed = seed;
  c.num_images = 3;
  c.width = 160;
  c.height = 120;
  c.supersample = 1;
  c.scan_spacing = 0.1;
  return c;
}

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

bool InsideBox(const Box& b, const Eigen::Vector3d& p, double eps) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const Eigen::Vector3d q = p - b.center;
  const Eigen::Vector3d l(c * q.x() + s * q.y(), -s * q.x() + c * q.y(), q.z());
  return (l.cwiseAbs() - b.half).maxCoeff() < -eps;
}

// A default-preset room of `shape`, the walk on odd seeds and the collection on even ones.
SynthScene ShapedScene(std::uint64_t seed, RoomShape shape) {
  SynthConfig cfg = SynthPreset("default");
  cfg.seed = seed;
  cfg.room_shape = shape;
  if (seed % 2 == 0) cfg.path = CapturePath::kCollection;
  return GenerateScene(cfg);
}

}  // namespace

TEST(Synth, SameSeedGivesByteIdenticalOutput) {
  test::TempDir dir;
  SynthConfig a = Tiny(11);
  a.threads = 1;
  SynthConfig b = Tiny(11);
  b.threads = 2;  // threading must not change a byte
  WriteSynthDataset(a, dir / "a");
  WriteSynthDataset(b, dir / "b");
  for (const char* f : {"truth.json", "scan.ply", "images/img_0000.jpg", "images/img_0002.jpg"})
    EXPECT_EQ(Bytes(dir / "a" / f), Bytes(dir / "b" / f)) << f;
}

TEST(Synth, SeedsGiveDifferentLayouts) {
  std::set<std::string> layouts;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const SynthScene s = GenerateScene(Tiny(seed));
    std::string key = std::to_string(s.width) + "," + std::to_string(s.objects.size());
    for (const auto& o : s.objects) key += FurnitureClassName(o.cls);
    layouts.insert(key);
  }
  EXPECT_EQ(layouts.size(), 6u);
}

TEST(Synth, LayoutInvariantsOverManySeeds) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SynthConfig cfg = SynthPreset("default");
    cfg.seed = seed;
    const SynthScene s = GenerateScene(cfg);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_GE(s.width, cfg.min_width);
    EXPECT_LE(s.width, cfg.max_width);
    EXPECT_GE(s.ceiling, cfg.min_ceiling);
    EXPECT_LE(s.ceiling, cfg.max_ceiling);
    int tables = 0, seats = 0;
    for (const auto& o : s.objects) {
      const FurnitureHeights& h = cfg.heights;
      auto within = [&](const HeightPrior& p) {
        EXPECT_GE(o.top_height, p.lo) << FurnitureClassName(o.cls);
        EXPECT_LE(o.top_height, p.hi) << FurnitureClassName(o.cls);
      };
      switch (o.cls) {
        case FurnitureClass::kDesk: within(h.desk); ++tables; break;
        case FurnitureClass::kTable: within(h.table); ++tables; break;
        case FurnitureClass::kChair: within(h.chair); ++seats; break;
        case FurnitureClass::kOfficeChair: within(h.office_chair); ++seats; break;
        case FurnitureClass::kCounter: within(h.counter); break;
        case FurnitureClass::kDoor: within(h.door); break;
        case FurnitureClass::kSofa: within(h.sofa); break;
        default: break;
      }
      // The defining surface is the top of one of the object's parts.
      bool found = false;
      for (int b : o.boxes) {
        const Box& box = s.boxes[static_cast<std::size_t>(b)];
        found = found || std::abs(box.center.z() + box.half.z() - o.top_height) < 1e-9;
      }
      EXPECT_TRUE(found) << FurnitureClassName(o.cls) << " has no part whose top is at " << o.top_height;
    }
    EXPECT_GE(tables, 1);
    EXPECT_GE(seats, 1);
    for (const auto& b : s.boxes) {
      EXPECT_GE(b.center.z() - b.half.z(), -1e-9);
      EXPECT_LE(b.center.z() + b.half.z(), s.ceiling + 1e-9);
    }
    for (const auto& p : s.poses) {
      EXPECT_GE(p.center.z(), cfg.min_camera_height - 1e-9);
      EXPECT_LE(p.center.z(), cfg.max_camera_height + 1e-9);
      const double pitch = std::asin(-p.R_cam_to_world.col(2).z()) * 180 / M_PI;
      EXPECT_GE(pitch, cfg.min_pitch_deg - 1e-6);
      EXPECT_LE(pitch, cfg.max_pitch_deg + 1e-6);
      EXPECT_NEAR(p.R_cam_to_world.determinant(), 1.0, 1e-9) << "right-handed camera";
      for (const auto& b : s.boxes) {
        EXPECT_FALSE(InsideBox(b, p.center, 0.0)) << p.name << " inside furniture";
      }
    }
  }
}

TEST(Synth, AnLShapedRoomIsTheRectangleLessAFullHeightCornerBlock) {
  int corners_seen[4] = {0, 0, 0, 0};
  for (std::uint64_t seed = 1; seed <= 24; ++seed) {
    const SynthScene s = ShapedScene(seed, RoomShape::kL);
    SCOPED_TRACE("seed " + std::to_string(seed));
    ASSERT_GE(s.corner_block, 0);
    const Box& block = s.boxes[static_cast<std::size_t>(s.corner_block)];
    const Eigen::Vector3d lo = block.center - block.half, hi = block.center + block.half;
    EXPECT_NEAR(lo.z(), 0, 1e-9);
    EXPECT_NEAR(hi.z(), s.ceiling, 1e-9);
    // In a corner: it touches one wall of each axis.
    const bool at_x0 = std::abs(lo.x()) < 1e-9, at_y0 = std::abs(lo.y()) < 1e-9;
    EXPECT_TRUE(at_x0 || std::abs(hi.x() - s.width) < 1e-9);
    EXPECT_TRUE(at_y0 || std::abs(hi.y() - s.depth) < 1e-9);
    ++corners_seen[at_x0 ? (at_y0 ? 0 : 3) : (at_y0 ? 1 : 2)];
    // The outline: six corners, counter-clockwise, its area the rectangle's less the block's.
    ASSERT_EQ(s.outline.size(), 6u);
    double twice = 0;
    for (std::size_t k = 0; k < 6; ++k)
      twice += s.outline[k].x() * s.outline[(k + 1) % 6].y() - s.outline[(k + 1) % 6].x() * s.outline[k].y();
    EXPECT_NEAR(twice / 2, s.width * s.depth - 4 * block.half.x() * block.half.y(), 1e-9);
    for (const auto& p : s.outline) EXPECT_FALSE(InsideBox(block, Eigen::Vector3d(p.x(), p.y(), 1.0), 1e-6));
    // Nothing stands in it and no camera is within half a metre of it.
    for (const auto& o : s.objects)
      for (int b : o.boxes) {
        const Box& part = s.boxes[static_cast<std::size_t>(b)];
        EXPECT_FALSE(InsideBox(block, Eigen::Vector3d(part.center.x(), part.center.y(), 1.0), 0.0))
            << FurnitureClassName(o.cls) << " in the corner block";
      }
    for (const auto& p : s.poses) {
      const Eigen::Vector2d c = p.center.head<2>();
      const Eigen::Vector2d gap = (lo.head<2>() - c).cwiseMax(c - hi.head<2>()).cwiseMax(0.0);
      EXPECT_GT(gap.norm(), 0.5) << p.name;
    }
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(corners_seen[k], 0) << "corner " << k;
  // The rectangle keeps its four corners and no block.
  const SynthScene r = GenerateScene(Tiny(3));
  EXPECT_EQ(r.corner_block, -1);
  EXPECT_EQ(r.outline.size(), 4u);
  EXPECT_THROW(ParseRoomShape("round"), Error);
}

TEST(Synth, AChamferedRoomIsTheRectangleLessACornerCutAcrossIt) {
  int corners_seen[4] = {0, 0, 0, 0};
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    const SynthScene s = ShapedScene(seed, RoomShape::kChamfer);
    SCOPED_TRACE("seed " + std::to_string(seed));
    ASSERT_GE(s.corner_block, 0);
    const Box& block = s.boxes[static_cast<std::size_t>(s.corner_block)];
    EXPECT_NEAR(block.center.z() - block.half.z(), 0, 1e-9);
    EXPECT_NEAR(block.center.z() + block.half.z(), s.ceiling, 1e-9);
    // Five corners, counter-clockwise; the cut is the side off both axes, on the block's face
    // towards the room, 0.8-1.8 m along each wall from the corner it replaces.
    ASSERT_EQ(s.outline.size(), 5u);
    const Eigen::Vector2d n(-std::sin(block.yaw), std::cos(block.yaw));
    const double face = n.dot(block.center.head<2>()) + block.half.y();
    double cut_area = -1;
    for (std::size_t k = 0; k < 5; ++k) {
      const Eigen::Vector2d &p = s.outline[k], &q = s.outline[(k + 1) % 5];
      if (std::abs(p.x() - q.x()) < 1e-9 || std::abs(p.y() - q.y()) < 1e-9) continue;
      EXPECT_LT(cut_area, 0) << "one side across a corner";
      EXPECT_NEAR(n.dot(p), face, 1e-9);
      EXPECT_NEAR(n.dot(q), face, 1e-9);
      const double legs[2] = {std::abs(q.x() - p.x()), std::abs(q.y() - p.y())};
      for (double leg : legs) {
        EXPECT_GE(leg, 0.8 - 1e-9);
        EXPECT_LE(leg, 1.8 + 1e-9);
      }
      cut_area = legs[0] * legs[1] / 2;
      const Eigen::Vector2d corner(p.x() == 0 || q.x() == 0 ? 0 : s.width, p.y() == 0 || q.y() == 0 ? 0 : s.depth);
      EXPECT_LT(n.dot(corner), face) << "the corner lies behind the face";
      ++corners_seen[corner.x() == 0 ? (corner.y() == 0 ? 0 : 3) : (corner.y() == 0 ? 1 : 2)];
    }
    EXPECT_NEAR(geometry::PolygonArea(s.outline), s.width * s.depth - cut_area, 1e-9);
    // Nothing but its skirting stands at it, and no camera within half a metre of it.
    for (const auto& o : s.objects)
      for (int b : o.boxes) {
        const Box& part = s.boxes[static_cast<std::size_t>(b)];
        EXPECT_GT(n.dot(part.center.head<2>()), face) << FurnitureClassName(o.cls) << " behind the cut";
      }
    for (const auto& p : s.poses) EXPECT_GT(n.dot(p.center.head<2>()) - face, 0.5) << p.name;
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(corners_seen[k], 0) << "corner " << k;
  EXPECT_STREQ(RoomShapeName(ParseRoomShape("chamfer")), "chamfer");
}

TEST(Synth, RoomKindsFurnishAsNamed) {
  // Counts of each class over 6 seeds per kind: what the scale corpus relies on each kind to hold.
  auto count = [](RoomKind kind, std::uint64_t seed) {
    SynthConfig cfg = SynthPreset("default");
    cfg.seed = seed;
    cfg.room_kind = kind;
    std::map<FurnitureClass, int> n;
    for (const auto& o : GenerateScene(cfg).objects) ++n[o.cls];
    return n;
  };
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    auto sparse = count(RoomKind::kSparse, seed);
    EXPECT_EQ(sparse[FurnitureClass::kDesk], 1);
    EXPECT_EQ(sparse[FurnitureClass::kChair] + sparse[FurnitureClass::kOfficeChair], 1);
    EXPECT_EQ(sparse[FurnitureClass::kTable] + sparse[FurnitureClass::kSofa] + sparse[FurnitureClass::kBed], 0);
    auto odd = count(RoomKind::kNonStandard, seed);
    for (FurnitureClass c : {FurnitureClass::kDesk, FurnitureClass::kTable, FurnitureClass::kChair,
                             FurnitureClass::kOfficeChair, FurnitureClass::kStool, FurnitureClass::kSofa,
                             FurnitureClass::kBed, FurnitureClass::kCounter})
      EXPECT_EQ(odd[c], 0) << FurnitureClassName(c);
    EXPECT_GE(odd[FurnitureClass::kLoungeChair], 1);
    auto kitchen = count(RoomKind::kKitchenDiner, seed);
    EXPECT_EQ(kitchen[FurnitureClass::kCounter], 1);
    EXPECT_EQ(kitchen[FurnitureClass::kTable], 1);
    EXPECT_GE(count(RoomKind::kOffice, seed)[FurnitureClass::kDesk], 2);
    EXPECT_EQ(count(RoomKind::kBedroom, seed)[FurnitureClass::kBed], 1);
    EXPECT_EQ(count(RoomKind::kLiving, seed)[FurnitureClass::kSofa], 1);
  }
  EXPECT_EQ(ParseRoomKind("kitchen_diner"), RoomKind::kKitchenDiner);
  const std::string msg = test::ErrorMessage([] { ParseRoomKind("garage"); }, ErrorKind::kUsage);
  EXPECT_NE(msg.find("--room-kind"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nonstandard"), std::string::npos) << msg;
}

TEST(Synth, ExactHeightsPutEveryClassAtItsMean) {
  SynthConfig cfg = SynthPreset("default");
  cfg.heights.CollapseToMeans();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    cfg.seed = seed;
    for (const auto& o : GenerateScene(cfg).objects) {
      if (o.cls == FurnitureClass::kDesk) {
        EXPECT_DOUBLE_EQ(o.top_height, cfg.heights.desk.mean);
      } else if (o.cls == FurnitureClass::kChair) {
        EXPECT_DOUBLE_EQ(o.top_height, cfg.heights.chair.mean);
      } else if (o.cls == FurnitureClass::kDoor) {
        EXPECT_DOUBLE_EQ(o.top_height, cfg.heights.door.mean);
      }
    }
  }
}

// The scale corpus draws from measured pieces, not the generator's table: desks average 75 cm
// (the thesis's rooms, 2.2 cm above the 74 cm reference) and reach 80 cm, where the generator's
// own desks stop at 78 cm.
TEST(Synth, SurveyedHeightsDrawDesksAsMeasuredNotAsTheGeneratorsTable) {
  SynthConfig cfg = SynthPreset("default");
  cfg.room_kind = RoomKind::kOffice;
  cfg.heights = SurveyedFurnitureHeights();
  double sum = 0, highest = 0;
  int desks = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    cfg.seed = seed;
    for (const auto& o : GenerateScene(cfg).objects)
      if (o.cls == FurnitureClass::kDesk) {
        EXPECT_GE(o.top_height, 0.70);
        EXPECT_LE(o.top_height, 0.80);
        sum += o.top_height;
        highest = std::max(highest, o.top_height);
        ++desks;
      }
  }
  ASSERT_GE(desks, 80);
  EXPECT_NEAR(sum / desks, 0.750, 0.004);
  EXPECT_GT(highest, FurnitureHeights().desk.hi);
}

TEST(Synth, TruthJsonAgreesWithTheScene) {
  test::TempDir dir;
  const SynthConfig cfg = Tiny(5);
  WriteSynthDataset(cfg, dir.path());
  const SynthScene scene = GenerateScene(cfg);
  std::ifstream in(dir / "truth.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "metricsfm-synth-truth");
  EXPECT_EQ(j["camera"]["model"], "SIMPLE_RADIAL");
  ASSERT_EQ(j["images"].size(), scene.poses.size());
  for (std::size_t i = 0; i < scene.poses.size(); ++i) {
    const auto& im = j["images"][i];
    EXPECT_TRUE(fs::exists(dir / "images" / im["name"].get<std::string>()));
    // The COLMAP pose is the inverse of the camera-to-world pose.
    Image colmap;
    for (int k = 0; k < 4; ++k) colmap.qvec[k] = im["colmap"]["qvec"][k];
    for (int k = 0; k < 3; ++k) colmap.tvec[k] = im["colmap"]["tvec"][k];
    EXPECT_LT((colmap.ProjectionCenter() - scene.poses[i].center).norm(), 1e-9);
    EXPECT_LT((colmap.RotationWorldToCamera().transpose() - scene.poses[i].R_cam_to_world).norm(), 1e-9);
  }
  ASSERT_EQ(j["objects"].size(), scene.objects.size());
  EXPECT_DOUBLE_EQ(j["objects"][0]["top_height"].get<double>(), scene.objects[0].top_height);
}

TEST(Synth, ScanPointsLieOnExposedSurfaces) {
  SynthConfig cfg = Tiny(8);
  const SynthScene s = GenerateScene(cfg);
  const PointCloud scan = SampleScan(s, 0.05);
  ASSERT_GT(scan.size(), 1000u);
  ASSERT_TRUE(scan.has_normals());
  std::size_t floor = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d p = scan.positions[i].cast<double>();
    // Never inside a solid (a point on a part's own face is on its boundary, not inside).
    for (const auto& b : s.boxes) {
      if (!b.cylinder) {
        ASSERT_FALSE(InsideBox(b, p, 1e-4)) << "scan point " << i << " inside furniture";
      }
    }
    ASSERT_GE(p.z(), -1e-4);
    ASSERT_LE(p.z(), s.ceiling + 1e-4);
    if (std::abs(p.z()) < 1e-6) ++floor;
  }
  // The floor shows at its area less what furniture covers: at least a third of the points of a bare floor.
  EXPECT_GT(static_cast<double>(floor), s.width * s.depth / (0.05 * 0.05) / 3);
  EXPECT_LT(static_cast<double>(floor), s.width * s.depth / (0.05 * 0.05) * 1.01);
}

TEST(Synth, VideoPathWritesAnMp4WithTimestamps) {
  test::TempDir dir;
  SynthConfig cfg = Tiny(3);
  cfg.path = CapturePath::kVideo;
  cfg.num_images = 12;
  cfg.motion_blur_samples = 2;
  WriteSynthDataset(cfg, dir.path());
  cv::VideoCapture video((dir / "video.mp4").string());
  ASSERT_TRUE(video.isOpened());
  int frames = 0;
  cv::Mat f;
  while (video.read(f)) ++frames;
  EXPECT_EQ(frames, 12);
  const SynthScene s = GenerateScene(cfg);
  for (std::size_t i = 1; i < s.poses.size(); ++i) {
    EXPECT_NEAR(s.poses[i].timestamp - s.poses[i - 1].timestamp, 1.0 / cfg.video_fps, 1e-12);
    // Walking speed: the step between frames is speed / fps, give or take the path's wobble.
    EXPECT_NEAR((s.poses[i].center - s.poses[i - 1].center).head<2>().norm(), cfg.video_speed / cfg.video_fps, 0.012);
  }
}

TEST(Synth, BadConfigIsAUsageError) {
  SynthConfig c = Tiny(1);
  c.min_width = 6;
  c.max_width = 4;
  EXPECT_NE(test::ErrorMessage([&] { GenerateScene(c); }, ErrorKind::kUsage).find("room width range"), std::string::npos);
  EXPECT_THROW(SynthPreset("nope"), Error);
}

// Images and truth agree, handedness included: COLMAP reconstructs a generated room and its
// camera centres map onto the true ones by one similarity.
TEST(Synth, ColmapReconstructsAGeneratedRoomAndMatchesTheTruth) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir ws;
  SynthConfig cfg = SynthPreset("demo");  // 30 images of 640 x 480
  cfg.seed = 2;
  WriteSynthDataset(cfg, ws / "scene");
  const SynthScene truth = GenerateScene(cfg);
  SparseOptions opt;
  opt.images = ws / "scene" / "images";
  Workspace workspace(ws / "ws");
  RunSparse(opt, workspace);
  const Reconstruction model = ReadModel(workspace.sparse_model());

  EXPECT_EQ(model.images.size(), truth.poses.size()) << "every image registers";
  EXPECT_LT(model.MeanReprojectionError(), 1.0);
  std::map<std::string, Eigen::Vector3d> est, gt;
  for (const auto& [id, im] : model.images) est[im.name] = im.ProjectionCenter();
  double path = 0;
  for (std::size_t i = 0; i < truth.poses.size(); ++i) {
    gt[truth.poses[i].name + ".jpg"] = truth.poses[i].center;
    if (i > 0) path += (truth.poses[i].center - truth.poses[i - 1].center).norm();
  }
  const auto fit = test::FitSimilarity(est, gt);
  std::printf("[ synth sfm ] %zu/%zu registered, reprojection %.3f px, centre RMS %.4f m = %.3f %% of the %.2f m path\n",
              model.images.size(), truth.poses.size(), model.MeanReprojectionError(), fit.rms, 100 * fit.rms / path, path);
  EXPECT_LT(fit.rms, 0.005 * path);
}
