// The Manhattan walls of src/dense/manhattan_walls.cpp on generated scene points: a 5 x 4 m room
// whose plain walls gave PatchMatch only noisy normals, and furniture set at an angle whose faces
// are textured (exact normals, many points). The walls must follow the room, not the furniture.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

#include "scene_points_fixture.hpp"

using metricsfm::dense::ManhattanWalls;
using metricsfm::dense::ScenePlane;
using metricsfm::dense::ScenePoint;
using metricsfm::dense::test::Floor;
using metricsfm::dense::test::kHeight;
using metricsfm::dense::test::kRoomX;
using metricsfm::dense::test::kRoomY;
using metricsfm::dense::test::Uniform;

namespace {

Eigen::Vector3f Yawed(float yaw, float x, float y, float z) {
  return {std::cos(yaw) * x - std::sin(yaw) * y, std::sin(yaw) * x + std::cos(yaw) * y, z};
}

// `count` points on the wall through `origin` along `along` (length `len`) facing `inward`, 5 mm
// off the plane, their normals turned at random by up to 45 degrees about up: a plain wall's
// PatchMatch normals, which say nothing of its direction (their 4-theta mean is zero).
void AddPlainWall(const Eigen::Vector3f& origin, const Eigen::Vector3f& along, float len, const Eigen::Vector3f& inward,
                  int count, Uniform& u, std::vector<ScenePoint>& pts) {
  for (int i = 0; i < count; ++i) {
    const float turn = (u() - 0.5f) * float(M_PI) / 2;
    const Eigen::Vector3f n = Eigen::AngleAxisf(turn, Eigen::Vector3f::UnitZ()) * inward;
    const Eigen::Vector3f X = origin + u() * len * along + Eigen::Vector3f(0, 0, 0.1f + u() * (kHeight - 0.2f)) +
                              (u() - 0.5f) * 0.01f * inward;
    pts.push_back({X, n, true});
  }
}

// A box (sideboards, a desk's modesty panel, shelving) at `yaw` about `centre`: its four vertical
// faces, `per_face` points each with exact normals (textured wood).
void AddTexturedBox(const Eigen::Vector3f& centre, float yaw, float half_x, float half_y, float top, int per_face, Uniform& u,
                    std::vector<ScenePoint>& pts) {
  for (int face = 0; face < 4; ++face) {
    const float sign = face % 2 ? -1.0f : 1.0f;
    for (int i = 0; i < per_face; ++i) {
      const float z = 0.08f + u() * (top - 0.08f);
      Eigen::Vector3f local, n_local;
      if (face < 2) {
        local = {sign * half_x, (2 * u() - 1) * half_y, z};
        n_local = {sign, 0, 0};
      } else {
        local = {(2 * u() - 1) * half_x, sign * half_y, z};
        n_local = {0, sign, 0};
      }
      const Eigen::Vector3f X = centre + Yawed(yaw, local.x(), local.y(), local.z());
      pts.push_back({X, Yawed(yaw, n_local.x(), n_local.y(), 0), true});
    }
  }
}

// The room x in [0, 5], y in [0, 4] with its floor, four plain walls, and two pieces of furniture
// set 20 degrees to the walls holding most of the vertical points.
std::vector<ScenePoint> RoomWithAngledFurniture() {
  Uniform u;
  std::vector<ScenePoint> pts;
  for (int i = 0; i < 6000; ++i) pts.push_back({Eigen::Vector3f(u() * kRoomX, u() * kRoomY, 0), Eigen::Vector3f::UnitZ(), true});
  AddPlainWall({0, 0, 0}, Eigen::Vector3f::UnitX(), kRoomX, Eigen::Vector3f::UnitY(), 1200, u, pts);
  AddPlainWall({0, kRoomY, 0}, Eigen::Vector3f::UnitX(), kRoomX, -Eigen::Vector3f::UnitY(), 1200, u, pts);
  AddPlainWall({0, 0, 0}, Eigen::Vector3f::UnitY(), kRoomY, Eigen::Vector3f::UnitX(), 1000, u, pts);
  AddPlainWall({kRoomX, 0, 0}, Eigen::Vector3f::UnitY(), kRoomY, -Eigen::Vector3f::UnitX(), 1000, u, pts);
  const float yaw = 20.0f * float(M_PI) / 180.0f;
  AddTexturedBox({2.2f, 1.6f, 0}, yaw, 1.2f, 0.35f, 0.75f, 2500, u, pts);
  AddTexturedBox({3.3f, 2.9f, 0}, yaw, 0.6f, 0.2f, 1.8f, 2500, u, pts);
  return pts;
}

}  // namespace

TEST(MvsManhattanWalls, FollowTheRoomNotFurnitureSetAtAnAngle) {
  const std::vector<ScenePoint> pts = RoomWithAngledFurniture();
  std::vector<Eigen::Vector3f> centers;
  for (int k = 0; k < 12; ++k)
    centers.emplace_back(2.5f + 0.6f * std::cos(0.5f * float(k)), 2.0f + 0.5f * std::sin(0.5f * float(k)), 1.4f);
  const std::vector<ScenePlane> walls = ManhattanWalls(pts, centers, Floor(), 0.01f, 0.05f, 0.06f);
  ASSERT_EQ(walls.size(), 4u);
  // Each wall: its inward normal and where it stands (n . X + d = 0 on it).
  struct Truth {
    Eigen::Vector3f n;
    Eigen::Vector3f on;
  };
  const std::vector<Truth> truth = {{Eigen::Vector3f::UnitY(), {1, 0, 1}},
                                    {-Eigen::Vector3f::UnitY(), {1, kRoomY, 1}},
                                    {Eigen::Vector3f::UnitX(), {0, 1, 1}},
                                    {-Eigen::Vector3f::UnitX(), {kRoomX, 1, 1}}};
  for (const Truth& t : truth) {
    const ScenePlane* match = nullptr;
    for (const ScenePlane& w : walls)
      if (w.n.dot(t.n) > std::cos(45.0f * float(M_PI) / 180.0f)) match = &w;
    ASSERT_NE(match, nullptr) << "no wall facing " << t.n.transpose();
    EXPECT_GT(match->n.dot(t.n), std::cos(1.0f * float(M_PI) / 180.0f)) << "wall facing " << t.n.transpose()
                                                                        << " turned: " << match->n.transpose();
    EXPECT_LT(std::abs(match->n.dot(t.on) + match->d), 0.03f) << "wall facing " << t.n.transpose() << " misplaced";
  }
}

TEST(MvsManhattanWalls, KeepTheNormalsYawWhereTheRectangleDoesNotDecide) {
  // A round patch of floor (what cameras looking down see) and two textured walls (exact normals)
  // touching it: a rectangle holds the patch about as tightly at any yaw, so the smallest one is
  // not markedly smaller than the walls' and must not overrule their normals.
  Uniform u;
  std::vector<ScenePoint> pts;
  while (pts.size() < 8000) {
    const float x = 4 * u(), y = 4 * u();
    if ((x - 2) * (x - 2) + (y - 2) * (y - 2) < 4) pts.push_back({Eigen::Vector3f(x, y, 0), Eigen::Vector3f::UnitZ(), true});
  }
  for (int i = 0; i < 1500; ++i) {
    const float t = 0.8f + 2.4f * u(), z = 0.1f + u() * (kHeight - 0.2f);
    pts.push_back({Eigen::Vector3f(t, 0.002f * (u() - 0.5f), z), Eigen::Vector3f::UnitY(), true});
    pts.push_back({Eigen::Vector3f(0.002f * (u() - 0.5f), t, z), Eigen::Vector3f::UnitX(), true});
  }
  const std::vector<Eigen::Vector3f> centers = {{2.0f, 2.0f, 1.4f}, {2.2f, 1.7f, 1.4f}, {1.7f, 2.2f, 1.4f}};
  const std::vector<ScenePlane> walls = ManhattanWalls(pts, centers, Floor(), 0.01f, 0.05f, 0.06f);
  ASSERT_EQ(walls.size(), 2u);
  for (const ScenePlane& w : walls) {
    EXPECT_GT(std::max(w.n.x(), w.n.y()), std::cos(1.0f * float(M_PI) / 180.0f)) << w.n.transpose();
    EXPECT_LT(std::abs(w.d), 0.02f) << "the wall facing " << w.n.transpose() << " stands at x or y = 0";
  }
}
