// Descriptors as unit float rows, and the dot products between two sets of them: the inner loop
// of matching and of vocabulary search. On processors with AVX2 and FMA (checked at run time, so one build runs
// everywhere) a hand-blocked kernel computes them; elsewhere Eigen's product does. Both give the
// same values to float rounding (the kernel's sums run in another order).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "metricsfm/io/database.hpp"

namespace metricsfm {

using DescriptorRows = Eigen::Matrix<float, Eigen::Dynamic, 128, Eigen::RowMajor>;

// Unit-length rows from COLMAP's stored descriptors (uint8 RootSIFT, or plain SIFT, whose
// L2-normalised rows are what either matcher compares). Every `stride`-th row when stride > 1.
DescriptorRows UnitDescriptors(const Descriptors& d, std::size_t stride = 1);
// The rows of every part, one part after another.
DescriptorRows StackRows(const std::vector<DescriptorRows>& parts);

enum class DotKernel { kAuto, kPortable };

// out[i * nb + j] = a_i . b_j for row-major a (na x 128) and b (nb x 128); out is na x nb.
void DescriptorDots(const float* a, std::size_t na, const float* b, std::size_t nb, float* out,
                    DotKernel kernel = DotKernel::kAuto);

// Whether kAuto uses the AVX2 kernel on this processor.
bool DescriptorDotsUseAvx2();

}  // namespace metricsfm
