// The AVX2 kernel: two rows of a against four of b at a time (eight accumulators, six loads per
// eight fused multiply-adds), b in tiles of 64 rows (32 KB) so that a tile stays in L1 while the
// rows of a pass over it. The descriptors are 128 floats: 16 steps of 8, no remainder.
#include "metricsfm/sfm/descriptor_dots.hpp"

#include <immintrin.h>

#include <Eigen/Core>
#include <algorithm>

#include "metricsfm/error.hpp"

namespace metricsfm {
namespace {

constexpr std::size_t kDims = 128;

__attribute__((target("avx2,fma"))) inline __m128 Sum4(__m256 c0, __m256 c1, __m256 c2, __m256 c3) {
  const __m256 h = _mm256_hadd_ps(_mm256_hadd_ps(c0, c1), _mm256_hadd_ps(c2, c3));
  return _mm_add_ps(_mm256_castps256_ps128(h), _mm256_extractf128_ps(h, 1));
}

__attribute__((target("avx2,fma"))) float Dot(const float* x, const float* y) {
  __m256 c = _mm256_setzero_ps();
  for (std::size_t k = 0; k < kDims; k += 8) c = _mm256_fmadd_ps(_mm256_loadu_ps(x + k), _mm256_loadu_ps(y + k), c);
  const __m128 s = _mm_add_ps(_mm256_castps256_ps128(c), _mm256_extractf128_ps(c, 1));
  const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
}

// Rows i and i + 1 of a (the same row twice when i is the last) against rows j..j+3 of b.
__attribute__((target("avx2,fma"))) void Block2x4(const float* a0, const float* a1, const float* b, float* out0,
                                                  float* out1) {
  __m256 c00 = _mm256_setzero_ps(), c01 = c00, c02 = c00, c03 = c00, c10 = c00, c11 = c00, c12 = c00, c13 = c00;
  for (std::size_t k = 0; k < kDims; k += 8) {
    const __m256 x0 = _mm256_loadu_ps(a0 + k), x1 = _mm256_loadu_ps(a1 + k);
    const __m256 y0 = _mm256_loadu_ps(b + k), y1 = _mm256_loadu_ps(b + kDims + k);
    const __m256 y2 = _mm256_loadu_ps(b + 2 * kDims + k), y3 = _mm256_loadu_ps(b + 3 * kDims + k);
    c00 = _mm256_fmadd_ps(x0, y0, c00);
    c01 = _mm256_fmadd_ps(x0, y1, c01);
    c02 = _mm256_fmadd_ps(x0, y2, c02);
    c03 = _mm256_fmadd_ps(x0, y3, c03);
    c10 = _mm256_fmadd_ps(x1, y0, c10);
    c11 = _mm256_fmadd_ps(x1, y1, c11);
    c12 = _mm256_fmadd_ps(x1, y2, c12);
    c13 = _mm256_fmadd_ps(x1, y3, c13);
  }
  _mm_storeu_ps(out0, Sum4(c00, c01, c02, c03));
  if (out1) _mm_storeu_ps(out1, Sum4(c10, c11, c12, c13));
}

__attribute__((target("avx2,fma"))) void DotsAvx2(const float* a, std::size_t na, const float* b, std::size_t nb,
                                                  float* out) {
  constexpr std::size_t kTile = 64;
  for (std::size_t j0 = 0; j0 < nb; j0 += kTile) {
    const std::size_t j1 = std::min(nb, j0 + kTile);
    for (std::size_t i = 0; i < na; i += 2) {
      const bool two = i + 1 < na;
      const float* a0 = a + i * kDims;
      const float* a1 = two ? a0 + kDims : a0;
      float* out0 = out + i * nb;
      float* out1 = two ? out0 + nb : nullptr;
      std::size_t j = j0;
      for (; j + 4 <= j1; j += 4) Block2x4(a0, a1, b + j * kDims, out0 + j, out1 ? out1 + j : nullptr);
      for (; j < j1; ++j) {
        out0[j] = Dot(a0, b + j * kDims);
        if (out1) out1[j] = Dot(a1, b + j * kDims);
      }
    }
  }
}

void DotsPortable(const float* a, std::size_t na, const float* b, std::size_t nb, float* out) {
  using Rows = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const auto ia = static_cast<Eigen::Index>(na), ib = static_cast<Eigen::Index>(nb), d = static_cast<Eigen::Index>(kDims);
  Eigen::Map<Rows>(out, ia, ib).noalias() = Eigen::Map<const Rows>(a, ia, d) * Eigen::Map<const Rows>(b, ib, d).transpose();
}

}  // namespace

DescriptorRows UnitDescriptors(const Descriptors& d, std::size_t stride) {
  if (d.size() > 0 && d.cols != 128) throw Error(ErrorKind::kBadInput, "descriptors are not 128-dimensional");
  stride = std::max<std::size_t>(1, stride);
  const std::size_t n = (d.size() + stride - 1) / stride;
  DescriptorRows rows(static_cast<Eigen::Index>(n), 128);
  for (std::size_t r = 0; r < n; ++r) {
    const std::uint8_t* src = d.data.data() + r * stride * 128;
    for (int c = 0; c < 128; ++c) rows(static_cast<Eigen::Index>(r), c) = static_cast<float>(src[c]);
    const float norm = rows.row(static_cast<Eigen::Index>(r)).norm();
    if (norm > 0) rows.row(static_cast<Eigen::Index>(r)) /= norm;
  }
  return rows;
}

DescriptorRows StackRows(const std::vector<DescriptorRows>& parts) {
  Eigen::Index rows = 0;
  for (const auto& p : parts) rows += p.rows();
  DescriptorRows out(rows, 128);
  Eigen::Index at = 0;
  for (const auto& p : parts) {
    out.middleRows(at, p.rows()) = p;
    at += p.rows();
  }
  return out;
}

bool DescriptorDotsUseAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return avx2;
}

void DescriptorDots(const float* a, std::size_t na, const float* b, std::size_t nb, float* out, DotKernel kernel) {
  if (na == 0 || nb == 0) return;
  if (kernel == DotKernel::kAuto && DescriptorDotsUseAvx2()) DotsAvx2(a, na, b, nb, out);
  else DotsPortable(a, na, b, nb, out);
}

}  // namespace metricsfm
