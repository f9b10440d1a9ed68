// Dot products between two sets of 128-dimensional descriptors, the inner loop of matching and
// of vocabulary search. On processors with AVX2 and FMA (checked at run time, so one build runs
// everywhere) a hand-blocked kernel computes them; elsewhere Eigen's product does. Both give the
// same values to float rounding (the kernel's sums run in another order).
#pragma once

#include <cstddef>

namespace metricsfm {

enum class DotKernel { kAuto, kPortable };

// out[i * nb + j] = a_i . b_j for row-major a (na x 128) and b (nb x 128); out is na x nb.
void DescriptorDots(const float* a, std::size_t na, const float* b, std::size_t nb, float* out,
                    DotKernel kernel = DotKernel::kAuto);

// Whether kAuto uses the AVX2 kernel on this processor.
bool DescriptorDotsUseAvx2();

}  // namespace metricsfm
