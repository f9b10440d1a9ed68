// The walls inside the Manhattan walls (src/dense/inner_walls.cpp) on generated scene points: the
// inner corner of an L-shaped room gets its two faces, bounded to where the corner stands; a bed
// (the floor ends at its foot too, but it is low) gets none; a tall shelf against a wall gets its
// front, no wider and no higher than the shelf.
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

// Floor points over the room except where `hidden` says something stands on it.
template <class Hidden>
void AddFloor(int count, Uniform& u, Hidden hidden, std::vector<ScenePoint>& pts) {
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3f X(u() * kRoomX, u() * kRoomY, 0);
    if (!hidden(X)) pts.push_back({X, Eigen::Vector3f::UnitZ(), true});
  }
}

// A plain vertical face from `a` to `b` (floor points) facing `inward`, `count` points up to
// `top`, 5 mm off the plane; PatchMatch's normals on it scatter by up to 45 degrees about up,
// except in 5 cm strips at its two ends (the corners' shading edges, matched exactly).
void AddFace(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& inward, float top, int count,
             Uniform& u, std::vector<ScenePoint>& pts) {
  const float len = (b - a).norm();
  for (int i = 0; i < count; ++i) {
    const float s = u() * len;
    const bool edge = s < 0.05f || s > len - 0.05f;
    const float turn = edge ? 0.0f : (u() - 0.5f) * float(M_PI) / 2;
    const Eigen::Vector3f n = Eigen::AngleAxisf(turn, Eigen::Vector3f::UnitZ()) * inward;
    const Eigen::Vector3f X = a + (s / len) * (b - a) + Eigen::Vector3f(0, 0, 0.1f + u() * (top - 0.1f)) +
                              (u() - 0.5f) * 0.01f * inward;
    pts.push_back({X, n, true});
  }
}

// Extra exactly matched points along a face's vertical edge at `at` (a corner's shading line).
void AddEdge(const Eigen::Vector3f& at, const Eigen::Vector3f& inward, float top, int count, Uniform& u,
             std::vector<ScenePoint>& pts) {
  for (int i = 0; i < count; ++i)
    pts.push_back({at + Eigen::Vector3f(0, 0, 0.1f + u() * (top - 0.1f)) + (u() - 0.5f) * 0.005f * inward, inward, true});
}

std::vector<Eigen::Vector3f> Cameras(float x0, float x1, float y0, float y1) {
  std::vector<Eigen::Vector3f> c;
  for (int k = 0; k < 12; ++k) c.emplace_back(x0 + (x1 - x0) * float(k % 4) / 3, y0 + (y1 - y0) * float(k / 4) / 2, 1.4f);
  return c;
}

// The walls facing `n` (within 5 degrees).
std::vector<const ScenePlane*> Facing(const std::vector<ScenePlane>& walls, const Eigen::Vector3f& n) {
  std::vector<const ScenePlane*> out;
  for (const auto& w : walls)
    if (w.n.dot(n) > std::cos(5.0f * float(M_PI) / 180.0f)) out.push_back(&w);
  return out;
}

// The room's four plain walls, the parts of them not hidden by a corner block [bx, 5] x [by, 4].
void AddOuterWalls(float bx, float by, Uniform& u, std::vector<ScenePoint>& pts) {
  AddFace({0, 0, 0}, {kRoomX, 0, 0}, Eigen::Vector3f::UnitY(), kHeight, 1500, u, pts);
  AddFace({0, 0, 0}, {0, kRoomY, 0}, Eigen::Vector3f::UnitX(), kHeight, 1200, u, pts);
  AddFace({0, kRoomY, 0}, {bx, kRoomY, 0}, -Eigen::Vector3f::UnitY(), kHeight, int(1500 * bx / kRoomX), u, pts);
  AddFace({kRoomX, 0, 0}, {kRoomX, by, 0}, -Eigen::Vector3f::UnitX(), kHeight, int(1200 * by / kRoomY), u, pts);
}

}  // namespace

TEST(MvsInnerWalls, TheInnerCornerOfAnLGetsItsTwoFacesWhereItStands) {
  // The block [3.5, 5] x [2.5, 4] floor to ceiling; its faces are plain but for their edges.
  const float bx = 3.5f, by = 2.5f;
  Uniform u;
  std::vector<ScenePoint> pts;
  AddFloor(20000, u, [&](const Eigen::Vector3f& X) { return X.x() > bx && X.y() > by; }, pts);
  AddOuterWalls(bx, by, u, pts);
  AddFace({bx, by, 0}, {bx, kRoomY, 0}, -Eigen::Vector3f::UnitX(), kHeight, 150, u, pts);
  AddFace({bx, by, 0}, {kRoomX, by, 0}, -Eigen::Vector3f::UnitY(), kHeight, 150, u, pts);
  AddEdge({bx, by, 0}, -Eigen::Vector3f::UnitX(), kHeight, 150, u, pts);  // the convex corner
  AddEdge({bx, by, 0}, -Eigen::Vector3f::UnitY(), kHeight, 150, u, pts);
  const std::vector<ScenePlane> walls = ManhattanWalls(pts, Cameras(0.8f, 3.0f, 0.8f, 2.0f), Floor(), 0.01f, 0.05f, 0.06f);
  ASSERT_EQ(walls.size(), 6u);
  EXPECT_EQ(ManhattanWalls(pts, Cameras(0.8f, 3.0f, 0.8f, 2.0f), Floor(), 0.01f, 0.05f, 0.06f, false).size(), 4u)
      << "MvsOptions::plane_inner_walls off keeps the four outer walls only";
  struct Expected {
    Eigen::Vector3f n;
    float level;          // the inner face's -n . X
    Eigen::Vector3f on;   // a point of the face
    Eigen::Vector3f off;  // a point of its plane out in the room, where the floor goes on behind
  };
  const std::vector<Expected> inner = {{-Eigen::Vector3f::UnitX(), bx, {bx, 3.3f, 2.3f}, {bx, 1.2f, 1.2f}},
                                       {-Eigen::Vector3f::UnitY(), by, {4.3f, by, 0.3f}, {1.5f, by, 1.2f}}};
  for (const Expected& e : inner) {
    const std::vector<const ScenePlane*> facing = Facing(walls, e.n);
    ASSERT_EQ(facing.size(), 2u) << "walls facing " << e.n.transpose();
    const ScenePlane* face = std::abs(facing[0]->d - e.level) < std::abs(facing[1]->d - e.level) ? facing[0] : facing[1];
    EXPECT_NEAR(face->d, e.level, 0.02f) << "face towards " << (-e.n).transpose();
    EXPECT_TRUE(face->Covers(e.on)) << "face towards " << (-e.n).transpose() << " misses " << e.on.transpose();
    EXPECT_FALSE(face->Covers(e.off)) << "face towards " << (-e.n).transpose() << " reaches " << e.off.transpose();
  }
}

TEST(MvsInnerWalls, ABedGetsNoneATallShelfItsFrontOnly) {
  // A bed [0.5, 2.5] x [0, 1.6], 0.55 high, against the wall y = 0; a shelf [3.6, 4.6] x
  // [3.65, 4.0], 1.9 high, against the wall y = 4. The floor under both is hidden.
  Uniform u;
  std::vector<ScenePoint> pts;
  auto under_bed = [](const Eigen::Vector3f& X) { return X.x() > 0.5f && X.x() < 2.5f && X.y() < 1.6f; };
  auto under_shelf = [](const Eigen::Vector3f& X) { return X.x() > 3.6f && X.x() < 4.6f && X.y() > 3.65f; };
  AddFloor(20000, u, [&](const Eigen::Vector3f& X) { return under_bed(X) || under_shelf(X); }, pts);
  AddOuterWalls(kRoomX, kRoomY, u, pts);
  for (int i = 0; i < 3000; ++i)  // the bed's textured top and foot
    pts.push_back({Eigen::Vector3f(0.5f + 2 * u(), 1.6f * u(), 0.55f), Eigen::Vector3f::UnitZ(), true});
  AddEdge({1.5f, 1.6f, 0}, Eigen::Vector3f::UnitY(), 0.55f, 400, u, pts);
  AddFace({0.5f, 1.6f, 0}, {2.5f, 1.6f, 0}, Eigen::Vector3f::UnitY(), 0.55f, 400, u, pts);
  AddFace({3.6f, 3.65f, 0}, {4.6f, 3.65f, 0}, -Eigen::Vector3f::UnitY(), 1.9f, 600, u, pts);  // the shelf's front
  AddEdge({4.1f, 3.65f, 0}, -Eigen::Vector3f::UnitY(), 1.9f, 300, u, pts);                     // books' spines
  const std::vector<ScenePlane> walls = ManhattanWalls(pts, Cameras(1.0f, 4.0f, 2.0f, 3.0f), Floor(), 0.01f, 0.05f, 0.06f);
  EXPECT_EQ(Facing(walls, Eigen::Vector3f::UnitY()).size(), 1u) << "the bed's foot became a wall";
  const std::vector<const ScenePlane*> facing = Facing(walls, -Eigen::Vector3f::UnitY());
  ASSERT_EQ(facing.size(), 2u);
  const ScenePlane* front = facing[0]->d < facing[1]->d ? facing[0] : facing[1];
  EXPECT_NEAR(front->d, 3.65f, 0.02f);
  EXPECT_TRUE(front->Covers({4.1f, 3.65f, 1.5f}));
  EXPECT_FALSE(front->Covers({4.1f, 3.65f, 2.3f})) << "the front reaches above the shelf";
  EXPECT_FALSE(front->Covers({3.0f, 3.65f, 1.0f})) << "the front reaches beside the shelf";
  EXPECT_EQ(walls.size(), 5u);
}
