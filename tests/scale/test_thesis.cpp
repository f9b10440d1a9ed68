// The thesis's Tables 4.1 and 4.3 (Kadamen 2015, chapter 4) reproduced with its reference
// values (chair 49 cm = mean of 45-53, desk 74 cm; normalised by 80 cm) and its averaging
// (mean of class ratios per room, mean of rooms), to the published 3 decimals; beside them our
// estimator on the same class heights. docs/scale.md holds the table.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "metricsfm/scale.hpp"
#include "thesis_reference.hpp"

namespace metricsfm {
namespace {

struct Room {
  const char* name;
  double desk, chair;              // average measured heights (units of the table)
  double desk_scale, chair_scale;  // published per-class scales
  double room_scale;               // published per-room average
};

double Round3(double v) { return std::round(v * 1000.0) / 1000.0; }

// Table 4.1: average heights in cm, reference 74 / 49 cm.
const Room kTable41[] = {
    {"Geomatics Postgraduate Lab", 75.22, 47.94, 1.016, 0.978, 0.997},
    {"EGS Seminar Room", 76.47, 50.01, 1.033, 1.021, 1.027},
    {"Snape 3C", 76.93, 48.54, 1.040, 0.991, 1.015},
};
constexpr double kOverall41 = 1.013;

// Table 4.3: heights normalised by 80 cm, reference 74/80 and 49/80. The thesis prints these
// averages to 2 decimals; where they equal Table 4.1's we use those heights / 80, and the three
// that differ (Postgrad chair, EGS chair, Snape desk) come from the table's Ratio column
// (-3.33 %, -0.30 %, +3.77 %): reference x (1 + ratio). The EGS chair scale is printed "0.97"
// beside a -0.30 % ratio and a 1.015 room average: 0.997. Snape's average is printed "0.014": 1.014.
const Room kTable43[] = {
    {"Geomatics Postgraduate Lab", 75.22 / 80, 0.6125 * (1 - 0.0333), 1.016, 0.967, 0.992},
    {"EGS Seminar Room", 76.47 / 80, 0.6125 * (1 - 0.0030), 1.033, 0.997, 1.015},
    {"Snape 3C", 0.925 * (1 + 0.0377), 48.54 / 80, 1.038, 0.991, 1.014},
};
constexpr double kOverall43 = 1.007;

void CheckTable(const Room (&rooms)[3], double desk_ref, double chair_ref, double overall) {
  std::vector<double> room_scales;
  for (const Room& r : rooms) {
    SCOPED_TRACE(r.name);
    EXPECT_DOUBLE_EQ(Round3(ThesisClassScale(r.desk, desk_ref)), r.desk_scale);
    EXPECT_DOUBLE_EQ(Round3(ThesisClassScale(r.chair, chair_ref)), r.chair_scale);
    const double s = ThesisRoomScale({{r.desk, desk_ref}, {r.chair, chair_ref}});
    EXPECT_NEAR(s, r.room_scale, 0.0005 + 1e-12);
    EXPECT_DOUBLE_EQ(Round3(s), r.room_scale);
    room_scales.push_back(s);
  }
  EXPECT_DOUBLE_EQ(Round3(ThesisOverallScale(room_scales)), overall);
}

TEST(Thesis, Table41ReproducedToThreeDecimals) { CheckTable(kTable41, 74.0, 49.0, kOverall41); }

TEST(Thesis, Table43ReproducedToThreeDecimals) { CheckTable(kTable43, 0.925, 0.6125, kOverall43); }

// A room's desk and chair segments at the table's heights (in metres as model units).
std::vector<PlaneSegment> RoomSegments(double desk_m, double chair_m) {
  std::vector<PlaneSegment> segs;
  auto add = [&](int id, double h) {
    PlaneSegment s;
    s.id = id;
    s.kind = SegmentClass::kHorizontal;
    s.height = h;
    s.centroid = {0, 0, h};
    s.num_points = 500;
    s.height_spread = 0.002;
    segs.push_back(s);
  };
  add(1, desk_m);
  add(2, chair_m);
  return segs;
}

// Our estimator on the same class heights. Its "scale" is metres per model unit, the inverse
// of the thesis's model/reference ratio, so 1/s is compared. With the thesis's own reference
// values (chair 49 +/- 2 cm, desk 74 +/- 2 cm) it lands between the two class ratios and within
// 1.5 % of the thesis's room average; with our default table (chair 46 cm) it reads the
// same heights as a larger model.
TEST(Thesis, OurEstimatorOnTheSameHeights) {
  const std::string thesis_table = R"({"format": "metricsfm-furniture-priors", "units": "metres",
    "classes": [{"name": "chair_seat", "mean": 0.49, "sd": 0.02}, {"name": "table_top", "mean": 0.74, "sd": 0.02}]})";
  const PriorTable thesis = ParsePriors(thesis_table, "thesis", "");
  const PriorTable ours = BundledPriors("EU");
  std::printf("%-28s %8s %8s %8s\n", "room (Table 4.1)", "thesis", "ours/th", "ours/EU");
  for (const Room& r : kTable41) {
    const auto segs = RoomSegments(r.desk / 100, r.chair / 100);
    const ScaleEstimate a = EstimateScale(segs, {}, thesis);
    const ScaleEstimate b = EstimateScale(segs, {}, ours);
    const double lo = std::min(r.desk_scale, r.chair_scale), hi = std::max(r.desk_scale, r.chair_scale);
    EXPECT_GT(1 / a.scale, lo);
    EXPECT_LT(1 / a.scale, hi);
    EXPECT_NEAR(1 / a.scale, r.room_scale, 0.015 * r.room_scale);
    EXPECT_GT(1 / b.scale, 1 / a.scale);  // lower chair prior: the same room reads larger
    ASSERT_EQ(a.evidence.size(), 2u);
    EXPECT_EQ(a.evidence[0].cls, "table_top");
    EXPECT_EQ(a.evidence[1].cls, "chair_seat");
    std::printf("%-28s %8.3f %8.3f %8.3f\n", r.name, r.room_scale, 1 / a.scale, 1 / b.scale);
  }
}

}  // namespace
}  // namespace metricsfm
