// The room tests' check of one figure: known, near the truth, its 95 % interval holding it.
#pragma once

#include <gtest/gtest.h>

#include "metricsfm/measure.hpp"

namespace metricsfm::test {

inline void ExpectCovers(const Measurement& m, double truth, double tol) {
  ASSERT_TRUE(m.known()) << m.basis;
  EXPECT_NEAR(m.value, truth, tol) << m.basis;
  EXPECT_LE(m.lo95, truth) << m.basis;
  EXPECT_GE(m.hi95, truth) << m.basis;
}

}  // namespace metricsfm::test
