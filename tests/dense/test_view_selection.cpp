// Which images the dense stage keeps of a model with more than it takes (SelectDenseViews) and
// the model cut to them (SubsetModel), on a hand-made model: a dense walk along a wall and a few
// cameras elsewhere that only they have.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "metricsfm/dense.hpp"
#include "metricsfm/io/camera_models.hpp"
#include "metricsfm/io/reconstruction.hpp"

using namespace metricsfm;

namespace {

// A camera at `centre` looking along +y (world), yawed by `yaw` radians about z.
Image CameraAt(std::uint32_t id, const Eigen::Vector3d& centre, double yaw = 0) {
  Image im;
  im.image_id = id;
  im.camera_id = 1;
  im.name = "f" + std::to_string(id) + ".jpg";
  // Camera axes in the world: x right, y down, z forward (+y of the world turned by yaw).
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Matrix3d cam_to_world;
  cam_to_world.col(0) = turn * Eigen::Vector3d(1, 0, 0);
  cam_to_world.col(1) = turn * Eigen::Vector3d(0, 0, -1);
  cam_to_world.col(2) = turn * Eigen::Vector3d(0, 1, 0);
  const Eigen::Matrix3d R = cam_to_world.transpose();
  const Eigen::Quaterniond q(R);
  im.qvec = {q.w(), q.x(), q.y(), q.z()};
  im.tvec = -R * centre;
  return im;
}

// 100 frames 2 cm apart along x at y = 0, then three cameras 3 m away at x = 10, 12, 14: points on
// the wall y = 2, each seen by the frames within 0.3 m of it and by any far camera within 0.3 m.
Reconstruction WalkAndThreeStrays() {
  Reconstruction model;
  Camera cam = MakeCamera(CameraModelId::kPinhole, 640, 480, 500);
  cam.camera_id = 1;
  model.cameras.emplace(1, cam);
  for (std::uint32_t i = 0; i < 100; ++i) model.images.emplace(i + 1, CameraAt(i + 1, {0.02 * i, 0, 1.5}));
  for (std::uint32_t k = 0; k < 3; ++k) model.images.emplace(101 + k, CameraAt(101 + k, {10.0 + 2 * k, 0, 1.5}));
  std::uint64_t pid = 1;
  for (double x = -0.5; x < 15; x += 0.05, ++pid) {
    Point3D p;
    p.point3D_id = pid;
    p.xyz = {x, 2, 1.5};
    for (auto& [id, im] : model.images) {
      if (std::abs(im.ProjectionCenter().x() - x) > 0.3) continue;
      Point2D obs;
      obs.xy = {320 + 500 * (x - im.ProjectionCenter().x()) / 2, 240};
      obs.point3D_id = pid;
      im.points2D.push_back(obs);
      p.track.push_back({id, static_cast<std::uint32_t>(im.points2D.size() - 1)});
    }
    if (p.track.size() >= 2) model.points3D.emplace(pid, p);
    else
      for (const TrackElement& t : p.track) model.images.at(t.image_id).points2D[t.point2D_idx].point3D_id = kInvalidPoint3DId;
  }
  return model;
}

}  // namespace

TEST(DenseViews, FarthestPosesKeepTheStraysAndSpreadTheRestAlongTheWalk) {
  const Reconstruction model = WalkAndThreeStrays();
  model.Validate("test model");
  EXPECT_EQ(SelectDenseViews(model, 0).size(), 103u) << "0: every image";
  EXPECT_EQ(SelectDenseViews(model, 500).size(), 103u);
  const std::vector<std::uint32_t> kept = SelectDenseViews(model, 13);
  ASSERT_EQ(kept.size(), 13u);
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  EXPECT_EQ(kept.front(), 1u) << "the first frame starts the set";
  for (std::uint32_t stray : {101u, 102u, 103u})
    EXPECT_TRUE(std::count(kept.begin(), kept.end(), stray)) << "camera " << stray << " sees what no frame does";
  // Ten frames over the 1.98 m walk: no gap between kept frames above twice the even spacing.
  std::vector<double> xs;
  for (std::uint32_t id : kept)
    if (id <= 100) xs.push_back(model.images.at(id).ProjectionCenter().x());
  ASSERT_EQ(xs.size(), 10u);
  for (std::size_t i = 1; i < xs.size(); ++i) EXPECT_LE(xs[i] - xs[i - 1], 2 * 1.98 / 9) << i;
  EXPECT_GE(xs.back(), 1.9) << "the walk's far end is kept";
}

TEST(DenseViews, TurningOnTheSpotCountsAsANewView) {
  // Ten cameras at one place turned 0-90 deg, ten 1 cm apart facing one way: a turn of 90 deg
  // at 2 m sees more new surface than 9 cm of walking, so of four kept two are turned ones.
  Reconstruction model = WalkAndThreeStrays();
  model.images.clear();
  model.points3D.clear();
  for (std::uint32_t i = 0; i < 10; ++i) model.images.emplace(i + 1, CameraAt(i + 1, {0, 0, 1.5}, i * M_PI / 18));
  for (std::uint32_t i = 0; i < 10; ++i) model.images.emplace(i + 11, CameraAt(i + 11, {0.01 * (i + 1), 0, 1.5}));
  Point3D p;
  p.point3D_id = 1;
  p.xyz = {0, 2, 1.5};
  model.points3D.emplace(1, p);  // a viewing distance of 2 m (its track is not read)
  model.points3D.at(1).track.push_back({1, 0});
  model.images.at(1).points2D.push_back({{320, 240}, 1});
  const std::vector<std::uint32_t> kept = SelectDenseViews(model, 4);
  EXPECT_GE(std::count_if(kept.begin(), kept.end(), [](std::uint32_t id) { return id <= 10; }), 2) << kept.size();
  EXPECT_TRUE(std::count(kept.begin(), kept.end(), 10u)) << "the most turned camera";
}

TEST(DenseViews, TheCutModelKeepsOnlyPointsTwoKeptImagesSee) {
  const Reconstruction model = WalkAndThreeStrays();
  const std::vector<std::uint32_t> kept = {1, 5, 9, 101, 102};
  const Reconstruction cut = SubsetModel(model, kept);
  cut.Validate("cut model");
  ASSERT_EQ(cut.images.size(), kept.size());
  EXPECT_EQ(cut.cameras.size(), 1u);
  ASSERT_FALSE(cut.points3D.empty());
  for (const auto& [pid, p] : cut.points3D) {
    EXPECT_GE(p.track.size(), 2u);
    for (const TrackElement& t : p.track) EXPECT_TRUE(std::count(kept.begin(), kept.end(), t.image_id));
    EXPECT_EQ(p.xyz, model.points3D.at(pid).xyz);
  }
  // Cameras 101 and 102 are 2 m apart and share no point: their observations are all cleared.
  for (const Point2D& obs : cut.images.at(101).points2D) EXPECT_EQ(obs.point3D_id, kInvalidPoint3DId);
  // Frames 1, 5 and 9 (8 cm apart) share the points between them.
  std::size_t seen_by_frame_5 = 0;
  for (const Point2D& obs : cut.images.at(5).points2D) seen_by_frame_5 += obs.point3D_id != kInvalidPoint3DId;
  EXPECT_GT(seen_by_frame_5, 5u);
  EXPECT_EQ(cut.images.at(5).points2D.size(), model.images.at(5).points2D.size()) << "2D points stay, ids cleared";
}
