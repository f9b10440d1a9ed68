// The window cost's two kernels. Both check only the window's four corners: the plane's depth
// in the source (the homography's third row) is affine over the window, so it is positive
// everywhere when it is at the corners, and a homography with positive depth maps the window's
// square onto the convex quadrilateral of the corners' images, which is inside the image when
// the corners are. That makes the per-sample loop branch-free, which the AVX2 kernel needs.
#include "window_ncc.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "metricsfm/error.hpp"

namespace metricsfm::dense {
namespace {

bool CornersInside(const float H[9], float u0, float v0, const SampleGrid& g, const SourceImage& s) {
  const float last = float((g.side - 1) * g.step);
  const float xmax = float(s.w - 1) - 1e-3f, ymax = float(s.h - 1) - 1e-3f;
  for (int c = 0; c < 4; ++c) {
    const float u = u0 + ((c & 1) ? last : 0.0f), v = v0 + ((c & 2) ? last : 0.0f);
    const float qz = H[6] * u + H[7] * v + H[8];
    if (qz <= 1e-6f) return false;
    const float x = (H[0] * u + H[1] * v + H[2]) / qz, y = (H[3] * u + H[4] * v + H[5]) / qz;
    if (!(x >= 0 && y >= 0 && x < xmax && y < ymax)) return false;
  }
  return true;
}

__attribute__((target("avx2,fma"))) inline __m128 HomographyRow(const float* h, __m128 u, __m128 v) {
  return _mm_fmadd_ps(v, _mm_set1_ps(h[1]), _mm_fmadd_ps(u, _mm_set1_ps(h[0]), _mm_set1_ps(h[2])));
}

// The same test with the four corners in the lanes of one SSE register.
__attribute__((target("avx2,fma"))) inline bool CornersInsideSse(const float H[9], float u0, float v0,
                                                                 const SampleGrid& g, const SourceImage& s) {
  const float last = float((g.side - 1) * g.step);
  const __m128 u = _mm_setr_ps(u0, u0 + last, u0, u0 + last), v = _mm_setr_ps(v0, v0, v0 + last, v0 + last);
  const __m128 qz = HomographyRow(H + 6, u, v);
  if (_mm_movemask_ps(_mm_cmple_ps(qz, _mm_set1_ps(1e-6f))) != 0) return false;
  const __m128 x = _mm_div_ps(HomographyRow(H, u, v), qz), y = _mm_div_ps(HomographyRow(H + 3, u, v), qz);
  const __m128 zero = _mm_setzero_ps();
  // Ordered compares, so a NaN fails as the scalar test's does.
  __m128 in = _mm_and_ps(_mm_cmpge_ps(x, zero), _mm_cmpge_ps(y, zero));
  in = _mm_and_ps(in, _mm_cmplt_ps(x, _mm_set1_ps(float(s.w - 1) - 1e-3f)));
  in = _mm_and_ps(in, _mm_cmplt_ps(y, _mm_set1_ps(float(s.h - 1) - 1e-3f)));
  return _mm_movemask_ps(in) == 0xF;
}

float CostFromSums(float sum, float sum2, float cross, int n) {
  const float var = sum2 - sum * sum / float(n);
  if (!(var > 1e-10f)) return kMaxWindowCost;
  return 1.0f - std::clamp(cross / std::sqrt(var), -1.0f, 1.0f);
}

float CostPortable(const float H[9], float u0, float v0, const SampleGrid& g, const float* rhat,
                   const SourceImage& s) {
  float sum = 0, sum2 = 0, cross = 0;
  for (int k = 0; k < g.n; ++k) {
    const float u = u0 + g.gx[k], v = v0 + g.gy[k];
    const float iz = 1.0f / (H[6] * u + H[7] * v + H[8]);
    const float x = (H[0] * u + H[1] * v + H[2]) * iz, y = (H[3] * u + H[4] * v + H[5]) * iz;
    const int x0 = int(x), y0 = int(y);
    const float ax = x - float(x0), ay = y - float(y0);
    const float* p = s.img + y0 * s.stride + x0;
    const float top = p[0] + ax * (p[1] - p[0]);
    const float bottom = p[s.stride] + ax * (p[s.stride + 1] - p[s.stride]);
    const float val = top + ay * (bottom - top);
    sum += val;
    sum2 += val * val;
    cross += rhat[k] * val;
  }
  return CostFromSums(sum, sum2, cross, g.n);
}

__attribute__((target("avx2,fma"))) float HorizontalSum(__m256 a) {
  const __m128 s = _mm_add_ps(_mm256_castps256_ps128(a), _mm256_extractf128_ps(a, 1));
  const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
}

// [a0 a1 b0 b1]: two 8-byte loads.
__attribute__((target("avx2,fma"))) inline __m128 Pairs(const float* a, const float* b) {
  return _mm_loadh_pi(_mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(a))), reinterpret_cast<const __m64*>(b));
}

// left[k] = row[i[k]], right[k] = row[i[k] + 1] for eight offsets i: one 8-byte load a sample,
// which on the CPUs we measured beats the gather instructions (they fetch element by element).
__attribute__((target("avx2,fma"))) inline void RowPairs(const float* row, const int* i, __m256& left,
                                                         __m256& right) {
  const __m256 a = _mm256_set_m128(Pairs(row + i[4], row + i[5]), Pairs(row + i[0], row + i[1]));
  const __m256 b = _mm256_set_m128(Pairs(row + i[6], row + i[7]), Pairs(row + i[2], row + i[3]));
  left = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));
  right = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1));
}

// Eight samples at a time; the last group's lanes past n sample the first position (padding
// offsets are zero, so inside the image) and are masked out of the sums.
__attribute__((target("avx2,fma"))) inline float CostAvx2(const float H[9], float u0, float v0, const SampleGrid& g,
                                                   const float* rhat, const SourceImage& s) {
  const __m256 h0 = _mm256_set1_ps(H[0]), h1 = _mm256_set1_ps(H[1]), h3 = _mm256_set1_ps(H[3]);
  const __m256 h4 = _mm256_set1_ps(H[4]), h6 = _mm256_set1_ps(H[6]), h7 = _mm256_set1_ps(H[7]);
  const __m256 px = _mm256_set1_ps(H[0] * u0 + H[1] * v0 + H[2]);
  const __m256 py = _mm256_set1_ps(H[3] * u0 + H[4] * v0 + H[5]);
  const __m256 pz = _mm256_set1_ps(H[6] * u0 + H[7] * v0 + H[8]);
  const __m256i stride = _mm256_set1_epi32(s.stride), lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m256 sum = _mm256_setzero_ps(), sum2 = _mm256_setzero_ps(), cross = _mm256_setzero_ps();
  for (int k = 0; k < g.n; k += 8) {
    const __m256 gx = _mm256_load_ps(g.gx + k), gy = _mm256_load_ps(g.gy + k);
    const __m256 qx = _mm256_fmadd_ps(gy, h1, _mm256_fmadd_ps(gx, h0, px));
    const __m256 qy = _mm256_fmadd_ps(gy, h4, _mm256_fmadd_ps(gx, h3, py));
    const __m256 iz = _mm256_div_ps(_mm256_set1_ps(1.0f), _mm256_fmadd_ps(gy, h7, _mm256_fmadd_ps(gx, h6, pz)));
    const __m256 x = _mm256_mul_ps(qx, iz), y = _mm256_mul_ps(qy, iz);
    const __m256i xi = _mm256_cvttps_epi32(x), yi = _mm256_cvttps_epi32(y);
    const __m256 ax = _mm256_sub_ps(x, _mm256_cvtepi32_ps(xi)), ay = _mm256_sub_ps(y, _mm256_cvtepi32_ps(yi));
    const __m256i at = _mm256_add_epi32(_mm256_mullo_epi32(yi, stride), xi);
    alignas(32) int i[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(i), at);
    __m256 p00, p01, p10, p11;
    RowPairs(s.img, i, p00, p01);
    RowPairs(s.img + s.stride, i, p10, p11);
    const __m256 top = _mm256_fmadd_ps(ax, _mm256_sub_ps(p01, p00), p00);
    const __m256 bottom = _mm256_fmadd_ps(ax, _mm256_sub_ps(p11, p10), p10);
    const __m256i live = _mm256_cmpgt_epi32(_mm256_set1_epi32(g.n - k), lanes);
    const __m256 val = _mm256_and_ps(_mm256_fmadd_ps(ay, _mm256_sub_ps(bottom, top), top), _mm256_castsi256_ps(live));
    const __m256 r = _mm256_maskload_ps(rhat + k, live);
    sum = _mm256_add_ps(sum, val);
    sum2 = _mm256_fmadd_ps(val, val, sum2);
    cross = _mm256_fmadd_ps(r, val, cross);
  }
  return CostFromSums(HorizontalSum(sum), HorizontalSum(sum2), HorizontalSum(cross), g.n);
}

__attribute__((target("avx2,fma"))) void CostsAvx2(const float (*H)[9], int sources, float u0, float v0,
                                                   const SampleGrid& grid, const float* rhat, const SourceImage* src,
                                                   float* costs) {
  for (int s = 0; s < sources; ++s)
    costs[s] = CornersInsideSse(H[s], u0, v0, grid, src[s]) ? CostAvx2(H[s], u0, v0, grid, rhat, src[s])
                                                            : kMaxWindowCost;
}

bool UseAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return avx2;
}

}  // namespace

SampleGrid::SampleGrid(int side_in, int step_in) : side(side_in), step(step_in), n(side_in * side_in) {
  if (side < 1 || step < 1 || n > kMaxWindowSamples)
    throw Error(ErrorKind::kInternal, "window of " + std::to_string(side) + " x " + std::to_string(side) +
                                          " samples: 1 to " + std::to_string(kMaxWindowSamples) + " supported");
  for (int k = 0; k < n; ++k) {
    gx[k] = float((k % side) * step);
    gy[k] = float((k / side) * step);
  }
}

void WarpedWindowCosts(const float (*H)[9], int sources, float u0, float v0, const SampleGrid& grid,
                       const float* rhat, const SourceImage* src, float* costs, NccKernel kernel) {
  if (kernel == NccKernel::kAuto && UseAvx2()) return CostsAvx2(H, sources, u0, v0, grid, rhat, src, costs);
  for (int s = 0; s < sources; ++s)
    costs[s] = CornersInside(H[s], u0, v0, grid, src[s]) ? CostPortable(H[s], u0, v0, grid, rhat, src[s])
                                                         : kMaxWindowCost;
}

}  // namespace metricsfm::dense
