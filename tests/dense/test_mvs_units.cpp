// The dense stage's passes one by one (src/dense/mvs.hpp) on three pinhole views of one textured,
// tilted plane whose depth is known at every pixel. A patch of the plane is uniform grey: there
// PatchMatch must give no depth and only the scene-plane fill may.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "mvs.hpp"

using namespace metricsfm;
using dense::DepthNormal;
using dense::ScenePlane;
using dense::View;

namespace {

constexpr int kWidth = 128, kHeight = 96;
constexpr float kFocal = 110;

// The plane z = 2 + 0.2 y of the middle camera's frame (the world), as n . X + d = 0.
const Eigen::Vector3f kPlaneN = Eigen::Vector3f(0, -0.2f, 1).normalized();
const float kPlaneD = -2.0f * kPlaneN.z();

bool InUniformPatch(const Eigen::Vector3f& X) { return std::abs(X.x()) < 0.25f && std::abs(X.y()) < 0.2f; }

float Hash01(int i, int j) {
  std::uint32_t h = std::uint32_t(i) * 73856093u ^ std::uint32_t(j) * 19349663u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return float(h & 0xffffu) / 65535.0f;
}

// Value noise on a 6 cm grid (about 3 pixels), grey 0.2..0.8; 0.5 exactly on the uniform patch.
float Texture(const Eigen::Vector3f& X) {
  if (InUniformPatch(X)) return 0.5f;
  const float gx = X.x() / 0.06f + 1000, gy = X.y() / 0.06f + 1000;
  const int i = int(std::floor(gx)), j = int(std::floor(gy));
  const float ax = gx - float(i), ay = gy - float(j);
  const float top = Hash01(i, j) + ax * (Hash01(i + 1, j) - Hash01(i, j));
  const float bottom = Hash01(i, j + 1) + ax * (Hash01(i + 1, j + 1) - Hash01(i, j + 1));
  return 0.2f + 0.6f * (top + ay * (bottom - top));
}

// Depth (camera z) of the plane at pixel (col, row) of `v`, and the world point there.
float TrueDepth(const View& v, float col, float row, Eigen::Vector3f* X = nullptr) {
  const Eigen::Vector3f ray_c = v.Kinv * Eigen::Vector3f(col, row, 1);
  const Eigen::Vector3f ray_w = v.R.transpose() * ray_c;
  const Eigen::Vector3f C = v.Center();
  const float z = -(kPlaneN.dot(C) + kPlaneD) / kPlaneN.dot(ray_w);
  if (X) *X = C + z * ray_w;
  return z;
}

View MakeView(const Eigen::Vector3f& center, std::vector<int> sources) {
  View v;
  v.name = "view";
  v.width = kWidth;
  v.height = kHeight;
  v.K << kFocal, 0, kWidth / 2, 0, kFocal, kHeight / 2, 0, 0, 1;
  v.Kinv = v.K.inverse();
  v.R = Eigen::Matrix3f::Identity();
  v.t = -center;
  v.depth_min = 1;
  v.depth_max = 4;
  v.sources = std::move(sources);
  v.gray = cv::Mat(kHeight, kWidth, CV_32F);
  for (int row = 0; row < kHeight; ++row)
    for (int col = 0; col < kWidth; ++col) {
      Eigen::Vector3f X;
      TrueDepth(v, float(col), float(row), &X);
      v.gray.at<float>(row, col) = Texture(X);
    }
  return v;
}

// Left, middle (the reference of the tests) and right, 25 cm apart: about 7 degrees at 2 m.
std::vector<View> ThreeViews() {
  return {MakeView({-0.25f, 0, 0}, {1, 2}), MakeView({0, 0, 0}, {0, 2}), MakeView({0.25f, 0, 0}, {1, 0})};
}

// The exact depth and normal (camera frame, towards the camera) of every pixel, cost 0.1.
DepthNormal TruthMap(const View& v) {
  DepthNormal m{DenseMap(kWidth, kHeight, 1), DenseMap(kWidth, kHeight, 3), DenseMap(kWidth, kHeight, 1), 0};
  Eigen::Vector3f n = v.R * kPlaneN;
  if (n.z() > 0) n = -n;
  for (int row = 0; row < kHeight; ++row)
    for (int col = 0; col < kWidth; ++col) {
      m.depth.at(row, col) = TrueDepth(v, float(col), float(row));
      m.cost.at(row, col) = 0.1f;
      for (int c = 0; c < 3; ++c) m.normal.at(row, col, c) = n(c);
      ++m.valid;
    }
  return m;
}

// Whether the whole matching window (radius 4, every 2nd pixel; or a wider `radius`) around a
// pixel of `v` is on the uniform patch, or wholly off it.
bool WindowUniform(const View& v, int col, int row, bool uniform, int radius = 4) {
  for (int dy = -radius; dy <= radius; dy += 2)
    for (int dx = -radius; dx <= radius; dx += 2) {
      Eigen::Vector3f X;
      TrueDepth(v, float(col + dx), float(row + dy), &X);
      if (InUniformPatch(X) != uniform) return false;
    }
  return true;
}

// Whether pixel (col, row) of `ref` lands at least `margin` pixels inside view `s`.
bool SeenBy(const View& ref, const View& s, int col, int row, float margin) {
  Eigen::Vector3f X;
  TrueDepth(ref, float(col), float(row), &X);
  const Eigen::Vector3f p = s.K * (s.R * X + s.t);
  const float x = p.x() / p.z(), y = p.y() / p.z();
  return x >= margin && y >= margin && x <= float(s.width - 1) - margin && y <= float(s.height - 1) - margin;
}

MvsOptions OneThread() {
  MvsOptions o;
  o.threads = 1;
  return o;
}

// A plane covering everything within 4 m of the origin (for the fill, apart from the detection).
ScenePlane WholePlane(const Eigen::Vector3f& n, float d) {
  ScenePlane p;
  p.n = n;
  p.d = d;
  p.u = n.unitOrthogonal();
  p.v = n.cross(p.u);
  p.cell = 0.02f;
  p.u0 = p.v0 = -4;
  p.mask = cv::Mat1b(400, 400, std::uint8_t(255));
  return p;
}

}  // namespace

TEST(MvsPatchMatch, RecoversThePlanesDepthAndLeavesUniformWindowsEmpty) {
  const auto views = ThreeViews();
  const DepthNormal m = dense::PatchMatchView(views, 1, OneThread());
  ASSERT_EQ(m.depth.width, kWidth);
  ASSERT_EQ(m.depth.height, kHeight);
  std::vector<float> errors;
  std::size_t textured = 0, uniform = 0, uniform_with_depth = 0;
  for (int row = 6; row < kHeight - 6; ++row)
    for (int col = 6; col < kWidth - 6; ++col) {
      const float d = m.depth.at(row, col);
      if (WindowUniform(views[1], col, row, true)) {
        ++uniform;
        uniform_with_depth += d > 0;
        continue;
      }
      if (!WindowUniform(views[1], col, row, false) || !SeenBy(views[1], views[0], col, row, 6) ||
          !SeenBy(views[1], views[2], col, row, 6))
        continue;
      ++textured;
      if (d > 0) errors.push_back(std::abs(d - TrueDepth(views[1], float(col), float(row))) / d);
    }
  ASSERT_GT(textured, 3000u);
  ASSERT_GT(uniform, 50u);
  EXPECT_EQ(uniform_with_depth, 0u) << "windows without texture must get no depth";
  EXPECT_GT(double(errors.size()), 0.9 * double(textured)) << "textured pixels with a depth";
  ASSERT_FALSE(errors.empty());
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.005) << "median relative depth error";
  EXPECT_LT(errors[errors.size() * 9 / 10], 0.02) << "90th percentile";
  EXPECT_EQ(m.valid, std::size_t(std::count_if(m.depth.data.begin(), m.depth.data.end(), [](float d) { return d > 0; })));
}

TEST(MvsGeometricFilter, KeepsConsistentDepthsAndRemovesWrongOnes) {
  const auto views = ThreeViews();
  std::vector<DepthNormal> maps;
  for (const auto& v : views) maps.push_back(TruthMap(v));
  // A band of the reference 10 % too far: no source sees a surface there.
  for (int row = 0; row < kHeight; ++row)
    for (int col = 40; col < 60; ++col) maps[1].depth.at(row, col) *= 1.1f;
  const DepthNormal f = dense::GeometricFilter(views, maps, 1, OneThread());
  std::size_t kept_wrong = 0, good = 0, kept_good = 0;
  for (int row = 0; row < kHeight; ++row)
    for (int col = 0; col < kWidth; ++col) {
      const float d = f.depth.at(row, col);
      if (d > 0) {
        EXPECT_EQ(d, maps[1].depth.at(row, col));
        EXPECT_EQ(f.cost.at(row, col), 0.1f);
        EXPECT_EQ(f.normal.at(row, col, 2), maps[1].normal.at(row, col, 2));
      }
      if (col >= 40 && col < 60) {
        kept_wrong += d > 0;
      } else if (SeenBy(views[1], views[0], col, row, 2) && SeenBy(views[1], views[2], col, row, 2)) {
        ++good;
        kept_good += d > 0;
      }
    }
  EXPECT_EQ(kept_wrong, 0u);
  ASSERT_GT(good, 5000u);
  EXPECT_EQ(kept_good, good) << "every true depth both sources see is confirmed";
  // One confirmation is not enough for min_consistent 2: the left view's map removed, pixels stay
  // only where the options accept a single source.
  maps[0].depth = DenseMap(kWidth, kHeight, 1);
  EXPECT_EQ(dense::GeometricFilter(views, maps, 1, OneThread()).valid, 0u);
  MvsOptions one = OneThread();
  one.min_consistent = 1;
  EXPECT_GT(dense::GeometricFilter(views, maps, 1, one).valid, good / 2);
}

TEST(MvsScenePlanes, DetectsThePlaneAmongOutliers) {
  const auto views = ThreeViews();
  std::vector<DepthNormal> maps;
  for (const auto& v : views) maps.push_back(TruthMap(v));
  // Every 10th pixel a random depth and normal (what the filter lets through on clutter).
  std::uint32_t k = 0;
  for (auto& m : maps)
    for (int row = 0; row < kHeight; ++row)
      for (int col = 0; col < kWidth; ++col)
        if (++k % 10 == 0) {
          m.depth.at(row, col) = 1 + 3 * Hash01(int(k), 1);
          const Eigen::Vector3f n =
              Eigen::Vector3f(Hash01(int(k), 2) - 0.5f, Hash01(int(k), 3) - 0.5f, -0.1f - Hash01(int(k), 4)).normalized();
          for (int c = 0; c < 3; ++c) m.normal.at(row, col, c) = n(c);
        }
  MvsOptions o = OneThread();
  o.plane_manhattan_walls = false;
  const std::vector<ScenePlane> planes = dense::DetectScenePlanes(views, maps, o);
  ASSERT_EQ(planes.size(), 1u);
  const ScenePlane& p = planes[0];
  EXPECT_GT(std::abs(p.n.dot(kPlaneN)), std::cos(0.5 * M_PI / 180)) << p.n.transpose();
  for (const Eigen::Vector3f& X : {Eigen::Vector3f(0, 0, 2), Eigen::Vector3f(0.4f, 0.3f, 2.06f), Eigen::Vector3f(-0.5f, -0.3f, 1.94f)}) {
    EXPECT_LT(std::abs(p.n.dot(X) + p.d), 0.004f) << X.transpose();
    EXPECT_TRUE(p.Covers(X)) << X.transpose();
  }
  EXPECT_FALSE(p.Covers(Eigen::Vector3f(5, 5, 3))) << "far outside what the views see";
}

TEST(MvsPlanarFill, GivesTheUniformPatchThePlanesDepthOnly) {
  const auto views = ThreeViews();
  std::vector<DepthNormal> maps;
  for (const auto& v : views) maps.push_back(TruthMap(v));
  // The reference as the filter leaves it: no depth on the uniform patch, nor on a textured block.
  std::size_t uniform = 0, deep = 0;
  for (int row = 0; row < kHeight; ++row)
    for (int col = 0; col < kWidth; ++col) {
      Eigen::Vector3f X;
      TrueDepth(views[1], float(col), float(row), &X);
      const bool textured_block = row >= 10 && row < 20 && col >= 10 && col < 20;
      if (!InUniformPatch(X) && !textured_block) continue;
      maps[1].depth.at(row, col) = 0;
      --maps[1].valid;
      uniform += WindowUniform(views[1], col, row, true);
      deep += WindowUniform(views[1], col, row, true, 8);
    }
  ASSERT_GT(deep, 20u);
  const MvsOptions o = OneThread();
  DepthNormal out;
  const std::size_t filled = dense::FillFromScenePlanes(views, maps, {WholePlane(kPlaneN, kPlaneD)}, 1, o, out);
  // Where the windows warped into the sources stay clear of the patch's edge (bilinear sampling
  // blends the texture in within a pixel of it), every pixel is filled.
  EXPECT_GE(filled, deep);
  EXPECT_LE(filled, uniform + uniform / 2);
  std::size_t deep_filled = 0;
  EXPECT_EQ(out.valid, maps[1].valid + filled);
  for (int row = 0; row < kHeight; ++row)
    for (int col = 0; col < kWidth; ++col) {
      const float d = out.depth.at(row, col);
      deep_filled += d > 0 && WindowUniform(views[1], col, row, true, 8);
      if (maps[1].depth.at(row, col) > 0) {
        EXPECT_EQ(d, maps[1].depth.at(row, col)) << "kept depths stay";
      } else if (d > 0) {
        EXPECT_NEAR(d, TrueDepth(views[1], float(col), float(row)), 1e-3f * d);
        EXPECT_TRUE(WindowUniform(views[1], col, row, true) || !WindowUniform(views[1], col, row, false))
            << "textured pixel filled at " << col << "," << row;
      }
    }
  EXPECT_EQ(deep_filled, deep);
  for (int row = 10; row < 20; ++row)
    for (int col = 10; col < 20; ++col) EXPECT_EQ(out.depth.at(row, col), 0) << "textured windows keep PatchMatch's verdict";
  // A plane 10 % in front of the surface: the sources' depths lie behind it (free space), nothing is filled.
  EXPECT_EQ(dense::FillFromScenePlanes(views, maps, {WholePlane(kPlaneN, 0.9f * kPlaneD)}, 1, o, out), 0u);
  EXPECT_EQ(out.valid, maps[1].valid);
}
