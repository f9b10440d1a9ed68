// The priors table: the bundled file parses and holds what anchors.md states; regions change
// the values they should; every malformed table is refused with a message naming the problem.
#include <gtest/gtest.h>

#include <fstream>

#include "metricsfm/scale.hpp"
#include "support/test_util.hpp"

namespace metricsfm {
namespace {

using test::ErrorMessage;

TEST(Priors, BundledTableHoldsTheStandards) {
  const PriorTable t = BundledPriors();
  EXPECT_EQ(t.region, "EU");
  ASSERT_NE(t.Find("chair_seat"), nullptr);
  ASSERT_NE(t.Find("table_top"), nullptr);
  ASSERT_NE(t.Find("kitchen_counter"), nullptr);
  ASSERT_NE(t.Find("door_leaf"), nullptr);
  EXPECT_NEAR(t.Find("table_top")->mean, 0.74, 1e-9);       // EN 527-1
  EXPECT_NEAR(t.Find("kitchen_counter")->mean, 0.91, 1e-9);  // EU 90-93 cm
  const FurniturePrior* school = t.Find("school_chair_seat");
  ASSERT_NE(school, nullptr);
  EXPECT_EQ(school->marks, (std::vector<double>{0.26, 0.31, 0.35, 0.38, 0.43, 0.46}));  // EN 1729-1
  EXPECT_FALSE(school->enabled);
  EXPECT_TRUE(t.Find("chair_seat")->enabled);
  // Real pieces stray from the standards: each class carries a heavy tail (docs/scale.md).
  EXPECT_NEAR(t.Find("table_top")->tail_weight, 0.1, 1e-12);
  EXPECT_NEAR(t.Find("chair_seat")->tail_sd_factor, 3.0, 1e-12);
  EXPECT_GE(t.Find("table_top")->sd, 0.02);   // the thesis measured desk tops at 72-80 cm
  EXPECT_GE(t.Find("chair_seat")->sd, 0.025);  // and accepted seats at 45-53 cm
  EXPECT_TRUE(t.Find("table_top")->open_below);  // on legs; a counter is a box
  EXPECT_TRUE(t.Find("chair_seat")->open_below);
  EXPECT_FALSE(t.Find("kitchen_counter")->open_below);
  const PriorTable own = ParsePriors(R"({"format": "metricsfm-furniture-priors", "tail_weight": 0.2,
      "classes": [{"name": "a", "mean": 0.5, "sd": 0.01}, {"name": "b", "mean": 0.8, "sd": 0.01, "tail_weight": 0}]})",
                                     "own.json", "");
  EXPECT_NEAR(own.Find("a")->tail_weight, 0.2, 1e-12);  // the table's default
  EXPECT_EQ(own.Find("b")->tail_weight, 0.0);            // a class's own value wins
  for (const auto& c : t.classes) {
    EXPECT_FALSE(c.source.empty()) << c.name;
    EXPECT_GT(c.sd, 0) << c.name;
    EXPECT_LE(c.lo, c.mean) << c.name;
    EXPECT_GE(c.hi, c.mean) << c.name;
  }
}

TEST(Priors, RegionsReplaceMeans) {
  EXPECT_NEAR(BundledPriors("US").Find("kitchen_counter")->mean, 0.914, 1e-9);  // 36 in
  EXPECT_NEAR(BundledPriors("Asia").Find("kitchen_counter")->mean, 0.86, 1e-9);
  EXPECT_NEAR(BundledPriors("UK").Find("door_leaf")->mean, 1.981, 1e-9);
  EXPECT_NEAR(BundledPriors("UK").Find("table_top")->mean, 0.74, 1e-9);  // no UK variant: default
  const std::string msg = ErrorMessage([] { BundledPriors("Mars"); });
  EXPECT_NE(msg.find("unknown region \"Mars\""), std::string::npos) << msg;
}

TEST(Priors, EnableOptionalClasses) {
  EXPECT_TRUE(BundledPriors("EU", {"school_table_top"}).Find("school_table_top")->enabled);
  const std::string msg = ErrorMessage([] { BundledPriors("EU", {"piano"}); });
  EXPECT_NE(msg.find("no class \"piano\""), std::string::npos) << msg;
}

TEST(Priors, UserTableFromFile) {
  test::TempDir dir;
  {
    std::ofstream f(dir / "mine.json");
    f << R"({"format": "metricsfm-furniture-priors", "classes": [
      {"name": "bench", "mean": 0.42, "sd": 0.01, "source": "measured"}]})";
  }
  const PriorTable t = LoadPriors(dir / "mine.json", "");
  ASSERT_EQ(t.classes.size(), 1u);
  EXPECT_EQ(t.classes[0].name, "bench");
  EXPECT_NEAR(t.classes[0].lo, 0.42 - 0.025, 1e-12);
  const std::string msg = ErrorMessage([&] { LoadPriors(dir / "missing.json", ""); });
  EXPECT_NE(msg.find("missing.json"), std::string::npos) << msg;
}

TEST(Priors, MalformedTablesAreRefused) {
  struct Case {
    const char* json;
    const char* expect;
  } cases[] = {
      {"{", "not valid JSON"},
      {R"({"format": "x", "classes": []})", "\"format\""},
      {R"({"format": "metricsfm-furniture-priors", "classes": []})", "non-empty"},
      {R"({"format": "metricsfm-furniture-priors", "classes": [{"name": "a", "sd": 0.01}]})", "missing \"mean\""},
      {R"({"format": "metricsfm-furniture-priors", "classes": [{"name": "a", "mean": 0.5, "sd": 0}]})", "sd must be"},
      {R"({"format": "metricsfm-furniture-priors", "classes": [{"name": "a", "mean": 50, "sd": 1}]})", "0.05-10 m"},
      {R"({"format": "metricsfm-furniture-priors", "classes": [{"name": "a", "mean": 0.5, "sd": 0.01},
         {"name": "a", "mean": 0.6, "sd": 0.01}]})", "listed twice"},
      {R"({"format": "metricsfm-furniture-priors", "units": "inches", "classes": [{"name": "a", "mean": 0.5, "sd": 0.01}]})",
       "units"},
      {R"({"format": "metricsfm-furniture-priors", "classes": [{"name": "a", "mean": 0.5, "sd": 0.01,
         "marks": [0.4, 0.5]}]})", "mark_sd"},
      {R"({"format": "metricsfm-furniture-priors", "classes": [{"name": "a", "mean": 0.5, "sd": 0.01, "default": false}]})",
       "no class is enabled"},
      {R"({"format": "metricsfm-furniture-priors", "background_weight": 1.5, "classes": [{"name": "a", "mean": 0.5, "sd": 0.01}]})",
       "background_weight"},
      {R"({"format": "metricsfm-furniture-priors", "tail_weight": 0.7, "classes": [{"name": "a", "mean": 0.5, "sd": 0.01}]})",
       "tail_weight"},
      {R"({"format": "metricsfm-furniture-priors", "classes": [{"name": "a", "mean": 0.5, "sd": 0.01, "tail_sd_factor": 1}]})",
       "\"tail_sd_factor\" must lie in 1-10"},
      {R"({"format": "metricsfm-furniture-priors", "classes": [{"name": "a", "mean": 0.5, "sd": 0.01, "below": "shelf"}]})",
       "\"below\" must be \"open\" or \"any\""},
  };
  for (const auto& c : cases) {
    const std::string msg = ErrorMessage([&] { ParsePriors(c.json, "user.json", ""); });
    EXPECT_NE(msg.find("user.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.json << " -> " << msg;
  }
}

}  // namespace
}  // namespace metricsfm
