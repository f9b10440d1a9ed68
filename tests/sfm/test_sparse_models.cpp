// Which of a mapper's models count as models of their own, and the step between its global
// adjustments (include/metricsfm/pipeline/sparse_stage.hpp).
#include <gtest/gtest.h>

#include "metricsfm/pipeline/sparse_stage.hpp"

using namespace metricsfm;

TEST(SparseModels, ClusterModelsInsideTheMergedOneAreNotCounted) {
  // The hierarchical mapper's output on a flat: the merged model and three cluster models whose
  // images are all in it, and one piece it could not merge.
  const std::set<std::uint32_t> merged = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const std::vector<std::set<std::uint32_t>> models = {merged, {1, 2, 3}, {4, 5, 6}, {8, 9, 10}};
  EXPECT_EQ(DistinctModels(models), 1u);
  std::vector<std::set<std::uint32_t>> with_piece = models;
  with_piece.push_back({10, 11, 12});  // one image shared, two of its own
  EXPECT_EQ(DistinctModels(with_piece), 2u);
  EXPECT_EQ(DistinctModels({merged, {20, 21, 22}, {30, 31, 32}}), 3u) << "the incremental mapper's separate models";
  EXPECT_EQ(DistinctModels({}), 0u);
}

TEST(SparseModels, GlobalAdjustmentsWidenOnlyAboveTheLimit) {
  SparseOptions opt;
  EXPECT_EQ(ResolveGlobalBaRatio(opt, 30), 1.1) << "COLMAP's own step";
  EXPECT_EQ(ResolveGlobalBaRatio(opt, opt.wide_global_ba_above), 1.1);
  EXPECT_EQ(ResolveGlobalBaRatio(opt, opt.wide_global_ba_above + 1), 1.4);
  opt.global_ba_ratio = 1.25;
  EXPECT_EQ(ResolveGlobalBaRatio(opt, 30), 1.25) << "an explicit step at any size";
  EXPECT_EQ(ResolveGlobalBaRatio(opt, 5000), 1.25);
}
