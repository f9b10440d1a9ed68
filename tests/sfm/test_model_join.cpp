// Joining models through shared images (sfm/model_join): a model split in two at a known
// similarity, the two halves sharing one camera whose keypoints both triangulated.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "metricsfm/error.hpp"
#include "metricsfm/io/camera_models.hpp"
#include "metricsfm/sfm/model_join.hpp"

namespace metricsfm {
namespace {

Image MakeImage(std::uint32_t id, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Image im;
  im.image_id = id;
  im.camera_id = 1;
  im.name = "img_" + std::to_string(id) + ".jpg";
  im.qvec = RotationToQuaternion(R);
  im.tvec = t;
  return im;
}

// The same image in the other frame: X_a = s R X_b + t, so R_b = R_a R and t_b = (R_a t + t_a) / s.
Image InOtherFrame(const Image& a, const Similarity& b_to_a) {
  Image b = a;
  const Eigen::Matrix3d Ra = a.RotationWorldToCamera();
  b.qvec = RotationToQuaternion(Ra * b_to_a.rotation);
  b.tvec = (Ra * b_to_a.translation + a.tvec) / b_to_a.scale;
  return b;
}

struct SplitModel {
  Reconstruction a, b;
  Similarity b_to_a;
};

// Cameras 1-3 in model a, 3-5 in model b; camera 3 (at a's origin, looking along +z) sees `points`
// points that both models triangulated, b's `outliers` of them displaced along their rays.
SplitModel Split(int points, int outliers, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  SplitModel m;
  m.b_to_a.scale = 2.7;
  m.b_to_a.rotation = Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  m.b_to_a.translation = Eigen::Vector3d(3, -1, 0.4);
  const Similarity a_to_b = m.b_to_a.Inverse();
  Camera cam = MakeCamera(CameraModelId::kPinhole, 800, 600, 600);
  cam.camera_id = 1;
  m.a.cameras[1] = m.b.cameras[1] = cam;
  std::vector<Image> truth;  // every camera in a's frame
  for (std::uint32_t id = 1; id <= 5; ++id) {
    const Eigen::Matrix3d R =
        id == 3 ? Eigen::Matrix3d::Identity()
                : Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized()).toRotationMatrix();
    truth.push_back(MakeImage(id, R, id == 3 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(u(rng), u(rng), u(rng))));
  }
  Image& shared = truth[2];
  for (int k = 0; k < points; ++k) {
    const Eigen::Vector3d xa(u(rng), u(rng), 4 + 2 * u(rng));
    Eigen::Vector3d xb = a_to_b.Apply(xa);
    if (k < outliers) xb = a_to_b.Apply(xa * 1.4);  // along the same ray from camera 3, 40 % too far
    shared.points2D.push_back({Eigen::Vector2d(400 + 600 * xa.x() / xa.z(), 300 + 600 * xa.y() / xa.z()),
                               static_cast<std::uint64_t>(k)});
    m.a.points3D[static_cast<std::uint64_t>(k)] = {static_cast<std::uint64_t>(k), xa, {0, 0, 0}, 0.5, {{3, static_cast<std::uint32_t>(k)}}};
    m.b.points3D[static_cast<std::uint64_t>(k)] = {static_cast<std::uint64_t>(k), xb, {0, 0, 0}, 0.5, {{3, static_cast<std::uint32_t>(k)}}};
  }
  for (const Image& im : truth) {
    if (im.image_id <= 3) m.a.images[im.image_id] = im;
    if (im.image_id >= 3) m.b.images[im.image_id] = InOtherFrame(im, m.b_to_a);
  }
  return m;
}

TEST(ModelJoin, OneSharedCameraAndItsPointsRecoverTheSimilarityBetweenTheModels) {
  const SplitModel m = Split(20, 0, 1);
  const auto join = JoinThroughSharedImages(m.a, m.b);
  ASSERT_TRUE(join.has_value());
  EXPECT_EQ(join->shared_images, 1u);
  EXPECT_EQ(join->anchor_image, 3u);
  EXPECT_EQ(join->points, 20u);
  EXPECT_EQ(join->agreeing, 20u);
  EXPECT_NEAR(join->other_to_ref.scale, 2.7, 1e-9);
  EXPECT_LT((join->other_to_ref.rotation - m.b_to_a.rotation).norm(), 1e-9);
  EXPECT_LT((join->other_to_ref.translation - m.b_to_a.translation).norm(), 1e-9);
}

TEST(ModelJoin, MergedPosesPutTheOtherModelsCamerasWhereTheyAreWithNoPointsTriangulated) {
  const SplitModel m = Split(20, 0, 2);
  const auto join = JoinThroughSharedImages(m.a, m.b);
  ASSERT_TRUE(join.has_value());
  const Reconstruction merged = MergedPoses(m.a, m.b, join->other_to_ref);
  ASSERT_EQ(merged.images.size(), 5u);
  EXPECT_TRUE(merged.points3D.empty());
  // Camera centres of b's cameras land at a's frame's truth: the map of b's centre.
  for (std::uint32_t id : {4u, 5u}) {
    const Eigen::Vector3d expected = m.b_to_a.Apply(m.b.images.at(id).ProjectionCenter());
    EXPECT_LT((merged.images.at(id).ProjectionCenter() - expected).norm(), 1e-9) << id;
    // and they look the same way: a point's camera coordinates agree up to the scale.
    const Eigen::Vector3d xa(0.3, -0.2, 5), xb = m.b_to_a.Inverse().Apply(xa);
    const Image& jb = m.b.images.at(id);
    const Image& jm = merged.images.at(id);
    const Eigen::Vector3d cam_b = jb.RotationWorldToCamera() * xb + jb.tvec;
    const Eigen::Vector3d cam_m = jm.RotationWorldToCamera() * xa + jm.tvec;
    EXPECT_LT((cam_m - 2.7 * cam_b).norm(), 1e-9) << id;
  }
  EXPECT_EQ(merged.images.at(3).tvec, m.a.images.at(3).tvec);  // the shared camera keeps a's pose
  for (const auto& [id, im] : merged.images) {
    EXPECT_EQ(im.points2D.size(), id == 3 ? 20u : 0u);
    for (const Point2D& p : im.points2D) EXPECT_EQ(p.point3D_id, kInvalidPoint3DId);
  }
}

TEST(ModelJoin, PointsTheModelsTriangulatedDifferentlyDoNotMoveTheScale) {
  const SplitModel m = Split(20, 5, 3);
  const auto join = JoinThroughSharedImages(m.a, m.b);
  ASSERT_TRUE(join.has_value());
  EXPECT_EQ(join->agreeing, 15u);
  EXPECT_NEAR(join->other_to_ref.scale, 2.7, 1e-9);
}

TEST(ModelJoin, TooFewOrDisagreeingPointsOrNoSharedCameraJoinNothing) {
  EXPECT_FALSE(JoinThroughSharedImages(Split(4, 0, 4).a, Split(4, 0, 4).b).has_value());  // 4 points < 5
  const SplitModel half = Split(20, 10, 5);  // half the points 40 % off: no one scale holds 60 %
  EXPECT_FALSE(JoinThroughSharedImages(half.a, half.b).has_value());
  SplitModel apart = Split(20, 0, 6);
  apart.b.images.erase(3);
  EXPECT_FALSE(JoinThroughSharedImages(apart.a, apart.b).has_value());
  ModelJoinOptions bad;
  bad.min_agreeing_share = 2;
  EXPECT_THROW(JoinThroughSharedImages(apart.a, apart.b, bad), Error);
}

}  // namespace
}  // namespace metricsfm
