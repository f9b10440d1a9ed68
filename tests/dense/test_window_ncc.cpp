// The window cost PatchMatch spends its time in (src/dense/window_ncc.hpp), both kernels, against
// a plain double-precision reference that tests every sample's position on its own (the kernels
// test only the window's corners).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "metricsfm/error.hpp"
#include "window_ncc.hpp"

using namespace metricsfm::dense;

namespace {

constexpr int kW = 97, kH = 71;  // odd sizes: no row is aligned to anything

std::vector<float> NoiseImage(std::mt19937& rng) {
  std::uniform_real_distribution<float> grey(0.1f, 0.9f);
  std::vector<float> img(std::size_t(kW) * kH);
  for (float& p : img) p = grey(rng);
  return img;
}

// Zero-mean, unit-norm window of `img` (side x side samples `step` apart from (u0, v0)).
std::vector<float> ReferenceWindow(const std::vector<float>& img, int u0, int v0, int side, int step) {
  std::vector<float> w;
  double sum = 0;
  for (int r = 0; r < side; ++r)
    for (int c = 0; c < side; ++c) {
      w.push_back(img[std::size_t(v0 + r * step) * kW + std::size_t(u0 + c * step)]);
      sum += w.back();
    }
  const double mean = sum / double(w.size());
  double ss = 0;
  for (float& x : w) {
    x = float(x - mean);
    ss += double(x) * x;
  }
  for (float& x : w) x = float(x / std::sqrt(ss));
  return w;
}

// The cost as its definition reads: every sample warped and tested, bilinear interpolation, NCC.
float ExpectedCost(const double H[9], float u0, float v0, const SampleGrid& g, const float* rhat,
                   const std::vector<float>& img) {
  double sum = 0, sum2 = 0, cross = 0;
  for (int k = 0; k < g.n; ++k) {
    const double u = u0 + (k % g.side) * g.step, v = v0 + (k / g.side) * g.step;
    const double z = H[6] * u + H[7] * v + H[8];
    if (z <= 1e-6) return kMaxWindowCost;
    const double x = (H[0] * u + H[1] * v + H[2]) / z, y = (H[3] * u + H[4] * v + H[5]) / z;
    if (!(x >= 0 && y >= 0 && x < kW - 1 - 1e-3 && y < kH - 1 - 1e-3)) return kMaxWindowCost;
    const int x0 = int(x), y0 = int(y);
    const double ax = x - x0, ay = y - y0;
    auto at = [&](int dx, int dy) { return double(img[std::size_t(y0 + dy) * kW + std::size_t(x0 + dx)]); };
    const double val = (1 - ay) * ((1 - ax) * at(0, 0) + ax * at(1, 0)) + ay * ((1 - ax) * at(0, 1) + ax * at(1, 1));
    sum += val;
    sum2 += val * val;
    cross += rhat[k] * val;
  }
  const double var = sum2 - sum * sum / g.n;
  if (var <= 1e-10) return kMaxWindowCost;
  return float(1 - std::clamp(cross / std::sqrt(var), -1.0, 1.0));
}

struct Case {
  double H[9];
  float u0, v0;
};

// Homographies from mild to strong: translations of up to 30 px (many windows leave the image),
// rotation, scale and perspective terms, some of which put a corner behind the source camera.
Case RandomCase(std::mt19937& rng, const SampleGrid& g) {
  std::uniform_real_distribution<double> unit(-1, 1);
  Case c{};
  const double a = 0.3 * unit(rng), s = 1 + 0.3 * unit(rng);
  c.H[0] = s * std::cos(a);
  c.H[1] = -s * std::sin(a);
  c.H[3] = s * std::sin(a);
  c.H[4] = s * std::cos(a);
  c.H[2] = 30 * unit(rng);
  c.H[5] = 30 * unit(rng);
  c.H[6] = 0.01 * unit(rng);
  c.H[7] = 0.01 * unit(rng);
  c.H[8] = 1 + 0.3 * unit(rng);
  const int extent = (g.side - 1) * g.step;
  std::uniform_int_distribution<int> u(0, kW - 1 - extent), v(0, kH - 1 - extent);
  c.u0 = float(u(rng));
  c.v0 = float(v(rng));
  return c;
}

void ExpectKernelsMatchTheDefinition(int side, int step) {
  std::mt19937 rng(std::uint32_t(side * 100 + step));
  const std::vector<float> ref = NoiseImage(rng), src = NoiseImage(rng);
  const SampleGrid g(side, step);
  ASSERT_EQ(g.n, side * side);
  const SourceImage image{src.data(), kW, kW, kH};
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Case c = RandomCase(rng, g);
    const std::vector<float> rhat = ReferenceWindow(ref, int(c.u0), int(c.v0), side, step);
    float Hf[1][9];
    for (int i = 0; i < 9; ++i) Hf[0][i] = float(c.H[i]);
    const float expected = ExpectedCost(c.H, c.u0, c.v0, g, rhat.data(), src);
    for (NccKernel kernel : {NccKernel::kAuto, NccKernel::kPortable}) {
      float cost = -1;
      WarpedWindowCosts(Hf, 1, c.u0, c.v0, g, rhat.data(), &image, &cost, kernel);
      EXPECT_NEAR(cost, expected, 2e-4f) << "side " << side << " trial " << trial << " kernel " << int(kernel);
    }
    (expected == kMaxWindowCost ? outside : inside)++;
  }
  // Both branches of the corner test were exercised.
  EXPECT_GT(inside, 100);
  EXPECT_GT(outside, 40);
}

}  // namespace

TEST(WindowCost, KernelsMatchThePerSampleDefinitionForEveryWindowSize) {
  ExpectKernelsMatchTheDefinition(5, 2);   // the default: 25 samples, a partial last group of 8
  ExpectKernelsMatchTheDefinition(3, 1);   // fewer samples than one group
  ExpectKernelsMatchTheDefinition(4, 3);   // exactly two groups
  ExpectKernelsMatchTheDefinition(11, 1);  // 121 samples, the largest grid PatchMatch builds
}

TEST(WindowCost, AGridLargerThanTheKernelsHoldIsRefused) {
  EXPECT_NO_THROW(SampleGrid(11, 1));
  EXPECT_THROW(SampleGrid(12, 1), metricsfm::Error);  // 144 samples
  EXPECT_THROW(SampleGrid(0, 1), metricsfm::Error);
}

TEST(WindowCost, AWindowAgainstItselfCostsNothingAndAShiftedOneWhatItsNccSays) {
  std::mt19937 rng(7);
  const std::vector<float> img = NoiseImage(rng);
  const SampleGrid g(5, 2);
  const SourceImage image{img.data(), kW, kW, kH};
  const std::vector<float> rhat = ReferenceWindow(img, 40, 30, 5, 2);
  const float identity[1][9] = {{1, 0, 0, 0, 1, 0, 0, 0, 1}};
  float cost = -1;
  WarpedWindowCosts(identity, 1, 40, 30, g, rhat.data(), &image, &cost);
  EXPECT_NEAR(cost, 0.0f, 1e-5f);
  // Three pixels to the right: the window of (43, 30), whose NCC with (40, 30)'s is computed here.
  const float shift[1][9] = {{1, 0, 3, 0, 1, 0, 0, 0, 1}};
  WarpedWindowCosts(shift, 1, 40, 30, g, rhat.data(), &image, &cost);
  const std::vector<float> other = ReferenceWindow(img, 43, 30, 5, 2);
  double ncc = 0;
  for (int k = 0; k < g.n; ++k) ncc += double(rhat[std::size_t(k)]) * other[std::size_t(k)];
  EXPECT_NEAR(cost, 1 - ncc, 1e-5);
  EXPECT_GT(cost, 0.3f);  // noise windows three pixels apart do not match
}

TEST(WindowCost, EachSourceGetsItsOwnCostAndAFlatSourceNone) {
  std::mt19937 rng(11);
  const std::vector<float> img = NoiseImage(rng), flat(std::size_t(kW) * kH, 0.5f);
  const SampleGrid g(5, 2);
  const SourceImage images[3] = {{img.data(), kW, kW, kH}, {flat.data(), kW, kW, kH}, {img.data(), kW, kW, kH}};
  const std::vector<float> rhat = ReferenceWindow(img, 20, 20, 5, 2);
  // The same image as the reference, the flat one, and the reference behind the camera (z < 0).
  const float H[3][9] = {{1, 0, 0, 0, 1, 0, 0, 0, 1}, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {1, 0, 0, 0, 1, 0, 0, 0, -1}};
  for (NccKernel kernel : {NccKernel::kAuto, NccKernel::kPortable}) {
    float costs[3] = {-1, -1, -1};
    WarpedWindowCosts(H, 3, 20, 20, g, rhat.data(), images, costs, kernel);
    EXPECT_NEAR(costs[0], 0.0f, 1e-5f);
    EXPECT_EQ(costs[1], kMaxWindowCost);
    EXPECT_EQ(costs[2], kMaxWindowCost);
  }
}
