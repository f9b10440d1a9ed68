// Internal to src/dense: the matching cost PatchMatch evaluates ~35 times a pixel per source
// view, 1 - NCC of a sparse reference window against the source image warped by a plane's
// homography. It is nearly all of the stereo's time, hence a portable and an AVX2 kernel.
#pragma once

namespace metricsfm::dense {

constexpr float kMaxWindowCost = 2.0f;  // no match: the window leaves the image or the plane is behind it
constexpr int kMaxWindowSamples = 128;

// A side x side grid of samples `step` pixels apart; gx, gy hold each sample's offset from the
// first one (row-major), padded with zeros to a multiple of 8.
struct SampleGrid {
  int side = 5, step = 2, n = 25;
  alignas(32) float gx[kMaxWindowSamples] = {}, gy[kMaxWindowSamples] = {};
  SampleGrid(int side, int step);
};

struct SourceImage {
  const float* img = nullptr;  // grey, row-major
  int stride = 0, w = 0, h = 0;
};

enum class NccKernel { kAuto, kPortable };

// costs[s] = 1 - NCC of the window whose first sample is reference pixel (u0, v0), warped by the
// row-major homography H[s] into src[s], for each of `sources` source views; `rhat` is the
// reference window, zero-mean and unit-norm (grid.n values). kMaxWindowCost where a sample falls
// outside the source or on the plane's far side, or the warped window is flat. The kernels agree
// to float rounding.
void WarpedWindowCosts(const float (*H)[9], int sources, float u0, float v0, const SampleGrid& grid,
                       const float* rhat, const SourceImage* src, float* costs, NccKernel kernel = NccKernel::kAuto);

}  // namespace metricsfm::dense
