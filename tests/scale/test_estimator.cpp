// The estimator on segment lists built by hand: exact recovery at any scale, robustness to
// distractors, the class ratios choosing the right mode, and each documented refusal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "metricsfm/scale.hpp"
#include "support/test_util.hpp"

namespace metricsfm {
namespace {

using test::ErrorMessage;

PlaneSegment Horizontal(int id, double height, std::size_t points = 400) {
  PlaneSegment s;
  s.id = id;
  s.kind = SegmentClass::kHorizontal;
  s.height = height;
  s.centroid = {0, 0, height};
  s.num_points = points;
  s.height_spread = 0.003 * height;
  return s;
}

// 4 chairs, 2 tables, 1 counter in metres, then expressed at `units_per_metre`.
std::vector<PlaneSegment> Room(double units_per_metre) {
  std::vector<PlaneSegment> segs;
  int id = 0;
  for (double h : {0.46, 0.46, 0.46, 0.46, 0.74, 0.74, 0.91}) segs.push_back(Horizontal(id++, h * units_per_metre));
  PlaneSegment floor = Horizontal(id++, 0.0, 5000);
  floor.is_floor = true;
  segs.push_back(floor);
  return segs;
}

TEST(Estimator, RecoversAnyScaleExactly) {
  const PriorTable priors = BundledPriors();
  for (double f : {0.05, 0.3, 1.0, 3.7, 20.0}) {
    const ScaleEstimate e = EstimateScale(Room(f), {}, priors);
    EXPECT_NEAR(e.scale * f, 1.0, 1e-4) << f;
    EXPECT_GT(e.rel_sigma, 0.005);
    EXPECT_LT(e.rel_sigma, 0.03);
    EXPECT_LT(e.lo95, 1 / f);
    EXPECT_GT(e.hi95, 1 / f);
    ASSERT_FALSE(e.modes.empty());
    EXPECT_GT(e.modes[0].posterior, 0.6);
    EXPECT_EQ(e.modes[0].assigned, 7);
    double wsum = 0;
    for (const auto& ev : e.evidence) wsum += ev.weight;
    EXPECT_NEAR(wsum, 1.0, 1e-9);
    ASSERT_EQ(e.evidence.size(), 7u);  // the floor is not evidence
    EXPECT_EQ(e.evidence[0].cls, "chair_seat");
    EXPECT_EQ(e.evidence[4].cls, "table_top");
    EXPECT_EQ(e.evidence[6].cls, "kitchen_counter");
    EXPECT_NEAR(e.evidence[4].height_m, 0.74, 1e-3);
  }
}

TEST(Estimator, DistractorsGoToTheBackground) {
  const PriorTable priors = BundledPriors();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> shelf(0.15, 2.2);
  std::vector<double> errors;
  for (int trial = 0; trial < 20; ++trial) {
    const double f = std::exp(std::uniform_real_distribution<double>(std::log(0.05), std::log(20.0))(rng));
    auto segs = Room(f);
    for (int i = 0; i < 6; ++i) segs.push_back(Horizontal(100 + i, shelf(rng) * f, 150));
    const ScaleEstimate e = EstimateScale(segs, {}, priors);
    errors.push_back(std::abs(e.scale * f - 1));
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.01);
  EXPECT_LT(errors.back(), 0.05);
}

// Chairs alone at 0.74 x would read as tables; with the tables at their ratio (0.74/0.46)
// above them, only the right scale explains both, and the other reading is an alternative.
TEST(Estimator, ClassRatiosRejectTheWrongMode) {
  const PriorTable priors = BundledPriors();
  std::vector<PlaneSegment> segs;
  for (int i = 0; i < 6; ++i) segs.push_back(Horizontal(i, 0.46 * 2.0));
  segs.push_back(Horizontal(6, 0.74 * 2.0));
  segs.push_back(Horizontal(7, 0.74 * 2.0));
  const ScaleEstimate e = EstimateScale(segs, {}, priors);
  EXPECT_NEAR(e.scale, 0.5, 0.005);
  EXPECT_GT(e.modes[0].posterior, 0.9);
  EXPECT_EQ(e.modes[0].explanation, "6 chair_seat, 2 table_top");
}

TEST(Estimator, RoomPriorsRankModes) {
  // Three tops at one height are tables or counters alone; a 2.6 m ceiling picks the reading,
  // cameras at 1.5 m confirm it, and each cue says what it added.
  const PriorTable priors = BundledPriors();
  std::vector<PlaneSegment> segs = {Horizontal(0, 0.74), Horizontal(1, 0.74), Horizontal(2, 0.74)};
  const std::string msg = ErrorMessage([&] { EstimateScale(segs, {}, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("several scales"), std::string::npos) << msg;
  // The refusal says what each reading means and what would decide.
  EXPECT_NE(msg.find("the surfaces at 0.74 m are table_top (3)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("m are kitchen_counter (3)"), std::string::npos) << msg;  // a reading of its own
  EXPECT_NE(msg.find("or the ceiling, not seen here,"), std::string::npos) << msg;
  ScaleContext ctx;
  ctx.ceiling_height = 2.6;
  ScaleOptions opt;
  opt.min_mode_posterior = 0.3;
  const ScaleEstimate e = EstimateScale(segs, ctx, priors, opt);
  EXPECT_NEAR(e.scale, 1.0, 0.05);
  ASSERT_GE(e.modes.size(), 2u);  // the other readings are reported as alternatives
  double sum = 0;
  for (const auto& m : e.modes) sum += m.posterior;
  EXPECT_LE(sum, 1.0 + 1e-9);
  EXPECT_GT(e.modes[0].posterior, e.modes[1].posterior);
  EXPECT_GT(std::abs(e.modes[1].scale - e.scale), 0.1 * e.scale);
  ASSERT_EQ(e.cues.size(), 1u);
  EXPECT_EQ(e.cues[0].name, "ceiling_height");
  EXPECT_NEAR(e.cues[0].value_m, 2.6 * e.scale, 1e-9);
  EXPECT_GT(e.cues[0].contribution, 0.5);  // nats for the table reading over the counter one

  ctx.camera_heights = {1.5, 1.4, 1.6, 1.5};
  const ScaleEstimate both = EstimateScale(segs, ctx, priors, opt);
  EXPECT_NEAR(both.scale, 1.0, 0.05);
  EXPECT_GT(both.modes[0].posterior, e.modes[0].posterior);
  ASSERT_EQ(both.cues.size(), 2u);
  EXPECT_EQ(both.cues[1].name, "camera_height");
  EXPECT_NEAR(both.cues[1].value_m, 1.5 * both.scale, 1e-9);

  // Without room priors nothing decides between them.
  ScaleOptions no_cues;
  no_cues.use_room_priors = false;
  const std::string off = ErrorMessage([&] { EstimateScale(segs, ctx, priors, no_cues); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(off.find("several scales"), std::string::npos) << off;
  // Tables and seats hold about equal shares (either may come first): under each, the ceiling and
  // the cameras as they would be.
  auto under_either = [&](const std::string& what, const std::string& value) {
    return off.find(what + " (" + value + " m under the first reading") != std::string::npos ||
           off.find(" m under the first reading, " + value + " m under the second)") != std::string::npos;
  };
  EXPECT_TRUE(under_either("the ceiling's height, if it is unusual", "2.6")) << off;
  EXPECT_TRUE(under_either("the cameras' height", "1.5")) << off;
}

// Four long, narrow tops at one height fit only worktops (too long for seats, too narrow for
// tables): one kind of height, whose class only the room can confirm. A room whose ceiling that
// reading puts 3.9 m up does not (further up, no reading fits at all).
TEST(Estimator, OneKindOfHeightTheRoomContradictsIsRefused) {
  const PriorTable priors = BundledPriors();
  std::vector<PlaneSegment> segs;
  for (int i = 0; i < 4; ++i) {
    PlaneSegment s = Horizontal(i, 0.455);
    s.centroid = {5.0 * i, 0, 0.455};
    s.extent = {1.6, 0.19, 0.0};
    segs.push_back(s);
  }
  ScaleContext ctx;
  ctx.ceiling_height = 1.3;  // 2.6 m as worktops
  const ScaleEstimate e = EstimateScale(segs, ctx, priors);
  EXPECT_NEAR(e.scale, 2.0, 0.04);
  EXPECT_EQ(e.status, "ok");
  EXPECT_NE(e.modes[0].explanation.find("4 kitchen_counter"), std::string::npos) << e.modes[0].explanation;

  ctx.ceiling_height = 1.95;
  const std::string msg = ErrorMessage([&] { EstimateScale(segs, ctx, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("one kind of furniture height only (the surfaces at 0.91 m are kitchen_counter (4))"),
            std::string::npos) << msg;
  EXPECT_NE(msg.find("ceiling stands 3.9 m above the floor, where no room has them"), std::string::npos) << msg;
  ScaleOptions best;
  best.accept_best = true;
  EXPECT_EQ(EstimateScale(segs, ctx, priors, best).status, "ambiguous");
}

// Seats, tables and a counter agree on one scale; a room whose ceiling or cameras that scale puts
// where rooms do not have them (4.3 m up, cameras at 2.4 m) is not called ok however well the
// furniture agrees, and the cues do not move the scale: refused, or ambiguous at the same scale.
TEST(Estimator, AnyReadingTheRoomContradictsIsNotOk) {
  const PriorTable priors = BundledPriors();
  const std::vector<PlaneSegment> segs = Room(1.0);
  ScaleContext ctx;
  ctx.ceiling_height = 2.6;
  const ScaleEstimate fine = EstimateScale(segs, ctx, priors);
  EXPECT_EQ(fine.status, "ok");
  EXPECT_NEAR(fine.scale, 1.0, 0.01);

  ctx.ceiling_height = 4.3;
  const std::string msg = ErrorMessage([&] { EstimateScale(segs, ctx, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("puts the ceiling 4.3 m above the floor, where rooms do not have it (2.0-3.6 m)"), std::string::npos)
      << msg;
  ScaleOptions best;
  best.accept_best = true;
  const ScaleEstimate kept = EstimateScale(segs, ctx, priors, best);
  EXPECT_EQ(kept.status, "ambiguous");
  EXPECT_NEAR(kept.scale, fine.scale, 0.02 * fine.scale) << "the cue refuses the reading, it does not choose another";

  ctx.ceiling_height = 2.6;
  ctx.camera_heights.assign(12, 2.4);
  const std::string cams = ErrorMessage([&] { EstimateScale(segs, ctx, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(cams.find("puts the cameras 2.4 m above the floor, where rooms do not have them (1.1-1.9 m)"),
            std::string::npos) << cams;
  ctx.camera_heights.assign(12, 1.5);
  EXPECT_EQ(EstimateScale(segs, ctx, priors).status, "ok");
}

// A horizontal segment whose plane tilts 6.5 degrees from level (book tops on a shelf board fitted
// as one plane, from photos) is no furniture top: with two seats it would make a counter-and-seats
// reading. Level within a degree, the same surface is evidence.
TEST(Estimator, ATiltedSurfaceIsNoFurnitureHeight) {
  const PriorTable priors = BundledPriors();
  std::vector<PlaneSegment> segs = {Horizontal(0, 0.45), Horizontal(1, 0.47), Horizontal(2, 0.90)};
  PlaneSegment floor = Horizontal(3, 0.0, 5000);
  floor.is_floor = true;
  segs.push_back(floor);
  const auto tilt = [&](double deg) {
    const double a = deg * M_PI / 180;
    segs[2].normal = {std::sin(a), 0, std::cos(a)};
  };
  const auto uses_top = [](const ScaleEstimate& e) {
    return std::any_of(e.evidence.begin(), e.evidence.end(), [](const auto& ev) { return ev.segment == 2; });
  };
  ScaleOptions best;
  best.accept_best = true;
  tilt(1.0);
  const ScaleEstimate level = EstimateScale(segs, {}, priors, best);
  EXPECT_EQ(level.status, "ok");
  EXPECT_TRUE(uses_top(level));
  tilt(6.5);
  const std::string msg = ErrorMessage([&] { EstimateScale(segs, {}, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("1 horizontal surface tilted more than 5 degrees from level was not read as furniture"),
            std::string::npos) << msg;
  const ScaleEstimate tilted = EstimateScale(segs, {}, priors, best);
  EXPECT_NE(tilted.status, "ok");
  EXPECT_FALSE(uses_top(tilted));
  EXPECT_TRUE(std::any_of(tilted.warnings.begin(), tilted.warnings.end(),
                          [](const std::string& w) { return w.find("tilted more than 5 degrees") != std::string::npos; }));
  best.max_surface_tilt_deg = 0;  // every horizontal segment, as before the rule
  EXPECT_TRUE(uses_top(EstimateScale(segs, {}, priors, best)));
}

// A cabinet's top at 0.69 m (sides down to the floor along its outline) is no table top, though
// its height would pass for one: read as a table it pulls the reading 3-4 % off. A table and two
// chairs on legs decide the scale alone.
TEST(Estimator, ABoxIsNoTableTop) {
  const PriorTable priors = BundledPriors();
  std::vector<PlaneSegment> segs = {Horizontal(0, 0.46), Horizontal(1, 0.46), Horizontal(2, 0.74),
                                    Horizontal(3, 0.69, 2000)};
  for (auto& s : segs) s.side_cover = 0.1;
  segs[0].extent = segs[1].extent = {0.45, 0.42, 0.01};
  segs[2].extent = {1.2, 0.8, 0.01};
  segs[3].extent = {0.8, 0.45, 0.01};  // no bed either
  segs[3].side_cover = 0.8;
  PlaneSegment floor = Horizontal(4, 0.0, 5000);
  floor.is_floor = true;
  segs.push_back(floor);
  const auto class_of_cabinet = [](const ScaleEstimate& e) {
    for (const auto& ev : e.evidence)
      if (ev.segment == 3) return ev.cls;
    return std::string("none");
  };
  ScaleOptions best;
  best.accept_best = true;
  const ScaleEstimate with = EstimateScale(segs, {}, priors, best);
  EXPECT_EQ(class_of_cabinet(with), "background");
  EXPECT_NEAR(with.scale, 1.0, 0.01);
  best.use_side_cover = false;
  const ScaleEstimate without = EstimateScale(segs, {}, priors, best);
  std::printf("a box read as a table: scale %.4f, with its sides read: %.4f\n", without.scale, with.scale);
  EXPECT_EQ(class_of_cabinet(without), "table_top");
  EXPECT_GT(without.scale, 1.02);
  // Half-closed (a desk with a drawer unit at one end) still reads as a table.
  segs[3].side_cover = 0.3;
  EXPECT_EQ(class_of_cabinet(EstimateScale(segs, {}, priors, ScaleOptions{.accept_best = true})), "table_top");
  // A chair and a cabinet alone: refused, and the refusal says the cabinet was not taken.
  segs[3].side_cover = 0.8;
  const std::vector<PlaneSegment> two = {segs[0], segs[3], segs[4]};
  const std::string msg = ErrorMessage([&] { EstimateScale(two, {}, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("; 1 top closed by sides down toward the floor, as a cabinet's, was not read as a table top or a seat"),
            std::string::npos) << msg;
}

TEST(Estimator, AFloorSeenInPartsNeedsTheCamerasToConfirmIt) {
  const PriorTable priors = BundledPriors();
  const double f = 3.0;  // model units per metre
  ScaleContext ctx;
  ctx.floor_found = false;
  ctx.floor_share = 0.01;
  ctx.camera_heights = {1.5 * f, 1.6 * f, 1.4 * f, 1.55 * f};
  const ScaleEstimate e = EstimateScale(Room(f), ctx, priors);
  EXPECT_NEAR(e.scale * f, 1.0, 0.01);
  ASSERT_EQ(e.warnings.size(), 1u);
  EXPECT_NE(e.warnings[0].find("seen only in parts (1 % of the cloud)"), std::string::npos) << e.warnings[0];
  EXPECT_NE(e.warnings[0].find("cameras stand 1.55 m above it"), std::string::npos) << e.warnings[0];
  // Found outright: no warning, the same scale.
  ScaleContext found = ctx;
  found.floor_found = true;
  const ScaleEstimate e2 = EstimateScale(Room(f), found, priors);
  EXPECT_TRUE(e2.warnings.empty());
  EXPECT_NEAR(e2.scale, e.scale, 1e-9 * e.scale);

  // Cameras 30 cm above the floor at the furniture's scale: not hand-held, so not a floor.
  ScaleContext low = ctx;
  low.camera_heights = {0.3 * f, 0.3 * f, 0.3 * f};
  std::string msg = ErrorMessage([&] { EstimateScale(Room(f), low, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("seen only in parts"), std::string::npos) << msg;
  // Too little of it, or no cameras to confirm it: no floor.
  ScaleContext scant = ctx;
  scant.floor_share = 0.001;
  msg = ErrorMessage([&] { EstimateScale(Room(f), scant, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("no floor was found"), std::string::npos) << msg;
  ScaleContext blind = ctx;
  blind.camera_heights.clear();
  msg = ErrorMessage([&] { EstimateScale(Room(f), blind, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("no floor was found"), std::string::npos) << msg;
}

TEST(Estimator, OneUnusualPieceWeakensTheReadingButCannotFlipIt) {
  // A low desk (70 cm) and a high chair (53 cm) among standard pieces, as real rooms hold: the
  // heavy tails keep them from pulling the scale, and they count for less than a standard piece.
  const PriorTable priors = BundledPriors();
  std::vector<PlaneSegment> segs;
  int id = 0;
  for (double h : {0.46, 0.47, 0.45, 0.74, 0.75, 0.70, 0.53}) segs.push_back(Horizontal(id++, 2.5 * h));
  const ScaleEstimate e = EstimateScale(segs, {}, priors);
  EXPECT_NEAR(e.scale * 2.5, 1.0, 0.012);
  EXPECT_EQ(e.status, "ok");
  double w_standard = 0, w_high_chair = 0;
  for (const auto& ev : e.evidence) {
    if (ev.segment == 0) w_standard = ev.weight;
    if (ev.segment == 6) w_high_chair = ev.weight;
  }
  EXPECT_GT(w_standard, 0);
  EXPECT_LT(w_high_chair, 0.5 * w_standard);  // explained by the chair class's tail, weakly

  // A plain Gaussian can only drop it to the background (2.6 sd out, past where the background
  // explains it better): the tail keeps it as weak evidence for the reading it fits.
  PriorTable plain = priors;
  for (auto& c : plain.classes) c.tail_weight = 0;
  const ScaleEstimate p = EstimateScale(segs, {}, plain);
  EXPECT_NEAR(p.scale * 2.5, 1.0, 0.012);
  for (const auto& ev : p.evidence)
    if (ev.segment == 6) {
      EXPECT_EQ(ev.cls, "background");
    }
}

TEST(Estimator, AcceptBestWritesTheBestReadingAsAmbiguous) {
  // Three tops at one height: tables, counters or seats at three scales. Refused by default ...
  const PriorTable priors = BundledPriors();
  const std::vector<PlaneSegment> segs = {Horizontal(0, 0.74), Horizontal(1, 0.74), Horizontal(2, 0.74)};
  const std::string msg = ErrorMessage([&] { EstimateScale(segs, {}, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("--accept-best"), std::string::npos) << msg;
  // ... and with accept_best the best reading, its posterior and the alternatives.
  ScaleOptions opt;
  opt.accept_best = true;
  const ScaleEstimate e = EstimateScale(segs, {}, priors, opt);
  EXPECT_EQ(e.status, "ambiguous");
  ASSERT_GE(e.modes.size(), 2u);
  EXPECT_LT(e.modes[0].posterior, opt.min_mode_posterior);
  ASSERT_FALSE(e.warnings.empty());
  EXPECT_EQ(e.warnings[0].rfind("ambiguous", 0), 0u) << e.warnings[0];
  // A room that decides stays "ok" with the option set; too little evidence is still refused.
  EXPECT_EQ(EstimateScale(Room(1), {}, priors, opt).status, "ok");
  EXPECT_THROW(EstimateScale({Horizontal(0, 0.46)}, {}, priors, opt), Error);
}

TEST(Estimator, RefusalsNameWhatIsMissing) {
  const PriorTable priors = BundledPriors();
  ScaleContext no_floor;
  no_floor.floor_found = false;
  std::string msg = ErrorMessage([&] { EstimateScale(Room(1), no_floor, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("no floor"), std::string::npos) << msg;

  PlaneSegment wall;
  wall.kind = SegmentClass::kVertical;
  wall.num_points = 1000;
  msg = ErrorMessage([&] { EstimateScale({wall}, {}, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("no horizontal surfaces"), std::string::npos) << msg;

  msg = ErrorMessage([&] { EstimateScale({Horizontal(0, 0.46)}, {}, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("only 1 segment"), std::string::npos) << msg;
  // A lone top of no size is a seat or a table top: both readings named, each with its scale.
  msg = ErrorMessage([&] { EstimateScale({Horizontal(0, 1.0)}, {}, priors); }, ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("what they could be: "), std::string::npos) << msg;
  EXPECT_NE(msg.find("are table_top (1)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("are chair_seat (1)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("another piece of furniture would decide"), std::string::npos) << msg;

  // Heights in a ratio no two furniture classes have: 1 : 3.
  msg = ErrorMessage([&] { EstimateScale({Horizontal(0, 1.0), Horizontal(1, 3.0), Horizontal(2, 9.0)}, {}, priors); },
                     ErrorKind::kScaleUndetermined);
  EXPECT_NE(msg.find("scale undetermined"), std::string::npos) << msg;
}

TEST(Estimator, DiscreteMarksFitSchoolFurniture) {
  // A classroom at EN 1729 size mark 5 (seat 43, table 71) with only the school classes: the
  // estimate lands on a pair of marks (5 and 6, 46 / 76, share the ratio: either is right).
  PriorTable priors = BundledPriors("EU", {"school_chair_seat", "school_table_top"});
  for (auto& c : priors.classes) c.enabled = c.name.starts_with("school_");
  std::vector<PlaneSegment> segs;
  for (int i = 0; i < 8; ++i) segs.push_back(Horizontal(i, 0.43 * 3));
  for (int i = 8; i < 12; ++i) segs.push_back(Horizontal(i, 0.71 * 3));
  ScaleOptions opt;
  opt.min_mode_posterior = 0.2;
  const ScaleEstimate e = EstimateScale(segs, {}, priors, opt);
  auto near_mark = [](double s3) { return std::min(std::abs(s3 - 1.0), std::abs(s3 - 0.46 / 0.43)) < 0.005; };
  EXPECT_TRUE(near_mark(e.scale * 3)) << e.scale * 3;
  EXPECT_NE(e.modes[0].explanation.find("8 school_chair_seat"), std::string::npos) << e.modes[0].explanation;
  EXPECT_NE(e.modes[0].explanation.find("4 school_table_top"), std::string::npos) << e.modes[0].explanation;
}

TEST(Combine, CorrelationLimitsAClassWeight) {
  ClassGroup chairs{0.46, 0.018, std::vector<double>(20, 0.46 * 1.02), {}, {}};
  ClassGroup tables{0.74, 0.015, {0.74 * 0.98}, {}, {}};
  const CombinedScale independent = CombineClassGroups({chairs, tables}, 0.0);
  const CombinedScale correlated = CombineClassGroups({chairs, tables}, 1.0);
  EXPECT_GT(independent.group_weight[0], 0.8);  // 20 chairs outvote one table
  EXPECT_LT(correlated.group_weight[0], 0.5);   // one kind of chair counts once
  EXPECT_LT(independent.rel_sigma, correlated.rel_sigma);
  EXPECT_NEAR(independent.group_weight[0] + independent.group_weight[1], 1.0, 1e-12);
  EXPECT_THROW(CombineClassGroups({}, 0.3), Error);
}

}  // namespace
}  // namespace metricsfm
