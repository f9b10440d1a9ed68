// The floor plan: sides drawn by what they rest on, the spans' dimension lines with their
// intervals, and the DXF read back by a minimal reader of our own (group code / value pairs), not
// by dxflib that wrote it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "metricsfm/floorplan.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "support/test_util.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

Measurement Figure(double value, double half, bool bound = false) {
  Measurement m;
  m.value = value;
  m.lo95 = bound ? value : value - half;
  m.hi95 = bound ? NAN : value + half;
  return m;
}

// A 5 x 3.5 m room turned by 20 degrees: three sides on walls (two seen, one extrapolated), one
// side the floor's extent.
RoomMeasurements TurnedRoom() {
  RoomMeasurements r;
  r.axis_deg = 20;
  const double t = 20 * M_PI / 180;
  const Eigen::Vector2d u(std::cos(t), std::sin(t)), v(-std::sin(t), std::cos(t)), o(1.0, -2.0);
  r.outline = {o, o + 5.0 * u, o + 5.0 * u + 3.5 * v, o + 3.5 * v};
  auto wall = [&](const Eigen::Vector2d& normal, const Eigen::Vector2d& on, bool seen) {
    WallMeasure w;
    w.normal = normal;
    w.offset = normal.dot(on);
    w.seen = seen;
    r.walls.push_back(w);
  };
  wall(v, o, true);             // the side from corner 0 to 1
  wall(-u, o + 5.0 * u, true);  // 1 to 2
  wall(-v, o + 3.5 * v, false); // 2 to 3, extrapolated; 3 to 0 has no wall
  r.length = Figure(5.0, 0.12);
  r.width = Figure(3.5, 0.08, true);
  r.floor_area = Figure(17.5, 0.9, true);
  r.ceiling_height = Figure(2.6, 0.05);
  return r;
}

TEST(FloorPlan, SidesAreDrawnByWhatTheyRestOnAndSpansCarryTheirIntervals) {
  const FloorPlan plan = BuildFloorPlan(TurnedRoom());
  ASSERT_EQ(plan.lines.size(), 4u);
  EXPECT_EQ(plan.lines[0].layer, PlanLayer::kWallSeen);
  EXPECT_EQ(plan.lines[1].layer, PlanLayer::kWallSeen);
  EXPECT_EQ(plan.lines[2].layer, PlanLayer::kWallExtrapolated);
  EXPECT_EQ(plan.lines[3].layer, PlanLayer::kOpenSide);
  ASSERT_EQ(plan.dimensions.size(), 2u);
  EXPECT_EQ(plan.dimensions[0].label, "5.00 m +- 0.12");  // the length, along the room's first axis
  EXPECT_NEAR((plan.dimensions[0].b - plan.dimensions[0].a).norm(), 5.0, 1e-9);
  EXPECT_EQ(plan.dimensions[1].label, "at least 3.50 m");
  EXPECT_NEAR((plan.dimensions[1].b - plan.dimensions[1].a).norm(), 3.5, 1e-9);
  for (const auto& d : plan.dimensions) {  // outside the room, parallel to what they measure
    EXPECT_NEAR((d.line_a - d.a).norm(), 0.5, 1e-9);
    EXPECT_NEAR((d.line_b - d.line_a).norm(), (d.b - d.a).norm(), 1e-9);
  }
  std::vector<std::string> texts;
  for (const auto& t : plan.texts) texts.push_back(t.text);
  EXPECT_NE(std::find(texts.begin(), texts.end(), "5.00 m (extrapolated)"), texts.end()) << ::testing::PrintToString(texts);
  EXPECT_NE(std::find(texts.begin(), texts.end(), "ceiling 2.60 m +- 0.05"), texts.end());
  EXPECT_NE(std::find(texts.begin(), texts.end(), "floor at least 17.50 m2"), texts.end());
  RoomMeasurements none;
  EXPECT_THROW(BuildFloorPlan(none), Error);
}

TEST(FloorPlan, AnLShapedRoomHasSixWallsAndItsLabelsInsideIt) {
  // 6 x 5 m less the 4 x 3 m corner at x > 2, y > 2, its axis at 90 degrees: the corners' mean
  // (2.67, 2.33) is in the cut corner, the area's centroid (2.33, 1.83) in the room.
  RoomMeasurements r;
  r.axis_deg = 90;
  r.outline = {{0, 0}, {6, 0}, {6, 2}, {2, 2}, {2, 5}, {0, 5}};
  r.outline_complete = true;
  for (std::size_t k = 0; k < 6; ++k) {
    const Eigen::Vector2d a = r.outline[k], b = r.outline[(k + 1) % 6], d = (b - a).normalized();
    WallMeasure w;
    w.normal = Eigen::Vector2d(-d.y(), d.x());
    w.offset = w.normal.dot(a);
    w.seen = true;
    r.walls.push_back(w);
  }
  r.width = Figure(5.0, 0.1);
  r.length = Figure(6.0, 0.1);
  r.floor_area = Figure(18.0, 0.5);
  r.ceiling_height = Figure(2.5, 0.05);
  const FloorPlan plan = BuildFloorPlan(r);
  ASSERT_EQ(plan.lines.size(), 6u);
  for (const auto& l : plan.lines) EXPECT_EQ(l.layer, PlanLayer::kWallSeen);
  const PlanText *floor = nullptr, *ceiling = nullptr;
  for (const auto& t : plan.texts) {
    if (t.text.rfind("floor ", 0) == 0) floor = &t;
    if (t.text.rfind("ceiling ", 0) == 0) ceiling = &t;
  }
  ASSERT_TRUE(floor && ceiling);
  auto in_room = [](const Eigen::Vector2d& p) { return p.x() > 0 && p.y() > 0 && p.x() < 6 && p.y() < 5 && !(p.x() > 2 && p.y() > 2); };
  EXPECT_TRUE(in_room(floor->at)) << floor->at.transpose();
  EXPECT_TRUE(in_room(ceiling->at)) << ceiling->at.transpose();
  EXPECT_GT(std::abs(floor->at.y() - ceiling->at.y()), 0.25) << "one line above the other on the page";
}

TEST(FloorPlan, SvgDrawsEveryLineAndLabel) {
  const std::string svg = FloorPlanSvg(BuildFloorPlan(TurnedRoom()), "test room");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("5.00 m \u00b1 0.12"), std::string::npos);
  EXPECT_NE(svg.find("class='wall extrapolated'"), std::string::npos);
  EXPECT_NE(svg.find("class='open'"), std::string::npos);
  std::size_t lines = 0;
  for (std::size_t p = 0; (p = svg.find("<line", p)) != std::string::npos; ++p) ++lines;
  EXPECT_EQ(lines, 4u + 2 * 5 + 1);  // sides, 5 lines per dimension, the scale bar
}

// Group code / value pairs of an ASCII DXF, and the entities of its ENTITIES section.
struct DxfEntity {
  std::string type;
  std::multimap<int, std::string> values;
  double Real(int code) const { return std::stod(values.find(code)->second); }
};
struct Dxf {
  std::map<std::string, std::string> header;  // $VARIABLE -> its first value
  std::vector<DxfEntity> entities;
};

Dxf ReadDxf(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::pair<int, std::string>> pairs;
  for (std::string code, value; std::getline(in, code) && std::getline(in, value);) {
    if (!value.empty() && value.back() == '\r') value.pop_back();
    pairs.emplace_back(std::stoi(code), value.substr(value.find_first_not_of(' ') == std::string::npos ? 0 : value.find_first_not_of(' ')));
  }
  Dxf d;
  std::string section;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto& [code, value] = pairs[i];
    if (code == 2 && i > 0 && pairs[i - 1] == std::pair<int, std::string>{0, "SECTION"}) section = value;
    if (section == "HEADER" && code == 9 && i + 1 < pairs.size()) d.header[value] = pairs[i + 1].second;
    if (section == "ENTITIES" && code == 0 && value != "ENDSEC") d.entities.push_back({value, {}});
    else if (section == "ENTITIES" && !d.entities.empty()) d.entities.back().values.emplace(code, value);
    if (code == 0 && value == "ENDSEC") section.clear();
  }
  return d;
}

TEST(FloorPlan, DxfReadsBackInMetresWithEveryWallOnItsLayer) {
  test::TempDir tmp;
  const RoomMeasurements room = TurnedRoom();
  const FloorPlan plan = BuildFloorPlan(room);
  WriteFloorPlanDxf(plan, tmp / "plan.dxf");
  EXPECT_FALSE(fs::exists(tmp / "plan.dxf.tmp"));
  const Dxf dxf = ReadDxf(tmp / "plan.dxf");
  EXPECT_EQ(dxf.header.at("$INSUNITS"), "6");  // metres
  EXPECT_EQ(dxf.header.at("$ACADVER"), "AC1015");
  std::map<std::string, std::vector<const DxfEntity*>> by_layer;
  for (const auto& e : dxf.entities) by_layer[e.values.find(8)->second].push_back(&e);
  ASSERT_EQ(by_layer["WALLS"].size(), 2u);
  ASSERT_EQ(by_layer["WALLS_EXTRAPOLATED"].size(), 1u);
  ASSERT_EQ(by_layer["OPEN_SIDES"].size(), 1u);
  for (std::size_t i = 0; i < 2; ++i) {  // the seen walls end at the outline's corners
    const DxfEntity& line = *by_layer["WALLS"][i];
    EXPECT_EQ(line.type, "LINE");
    EXPECT_NEAR(line.Real(10), room.outline[i].x(), 1e-6);
    EXPECT_NEAR(line.Real(20), room.outline[i].y(), 1e-6);
    EXPECT_NEAR(line.Real(11), room.outline[i + 1].x(), 1e-6);
    EXPECT_NEAR(line.Real(21), room.outline[i + 1].y(), 1e-6);
  }
  bool length_label = false;
  for (const DxfEntity* e : by_layer["DIMENSIONS"])
    if (e->type == "TEXT" && e->values.find(1)->second == "5.00 m %%p 0.12") {
      length_label = true;
      EXPECT_NEAR(e->Real(50), 20.0, 1e-6);  // along the room's axis, in degrees
      EXPECT_NEAR(e->Real(40), 0.14, 1e-9);  // text height in metres
    }
  EXPECT_TRUE(length_label);
  EXPECT_EQ(by_layer["DIMENSIONS"].size(), 2u * 6);  // 5 lines and a label per dimension
}

// A 0.9 m door in the first wall: its opening across the wall, the leaf and its swing inside the
// room within the leaf's reach, its label; and the same on the DXF's door layers.
TEST(FloorPlan, ADoorIsItsOpeningItsLeafAndItsSwing) {
  test::TempDir tmp;
  RoomMeasurements room = TurnedRoom();
  room.walls[0].segment = 10;
  const Eigen::Vector2d o = room.outline[0], u = (room.outline[1] - o).normalized(), v = room.walls[0].normal;
  DoorMeasure door;
  door.wall_segment = 10;
  door.centre = o + 2.0 * u;
  door.width = Figure(0.9, 0.05);
  room.doors.push_back(door);
  const FloorPlan plan = BuildFloorPlan(room);
  std::vector<PlanLine> opening, leaf;
  for (const auto& l : plan.lines) {
    if (l.layer == PlanLayer::kDoorOpening) opening.push_back(l);
    if (l.layer == PlanLayer::kDoor) leaf.push_back(l);
  }
  ASSERT_EQ(opening.size(), 1u);
  const Eigen::Vector2d hinge = opening[0].a, latch = opening[0].b;
  EXPECT_NEAR(std::min((hinge - (o + 1.55 * u)).norm(), (hinge - (o + 2.45 * u)).norm()), 0, 1e-9);
  EXPECT_NEAR((latch - hinge).norm(), 0.9, 1e-9);
  EXPECT_NEAR(u.dot(latch - hinge) * u.dot(hinge - latch), -0.81, 1e-9) << "across the wall, along it";
  ASSERT_EQ(leaf.size(), 13u);  // the leaf and 12 steps of its swing
  EXPECT_NEAR((leaf[0].b - (hinge + 0.9 * v)).norm(), 0, 1e-9) << "the leaf stands open at right angles";
  EXPECT_NEAR((leaf[1].a - latch).norm(), 0, 1e-9) << "the swing starts where the door closes";
  EXPECT_NEAR((leaf.back().b - leaf[0].b).norm(), 0, 1e-9) << "and ends at the open leaf";
  for (const auto& l : leaf)
    for (const Eigen::Vector2d& p : {l.a, l.b}) {
      EXPECT_GE(v.dot(p - o), -1e-9) << "the door swings into the room";
      EXPECT_LE((p - hinge).norm(), 0.9 + 1e-9) << "within the leaf's reach of its hinge";
    }
  bool label = false, length = false;
  for (const auto& t : plan.texts) {
    label |= t.text == "door 0.90 m +- 0.05";
    if (t.text == "5.00 m") {  // the wall's length, clear of the door's swing (its middle, 2.5 m along, is not)
      length = true;
      EXPECT_GT(std::abs(u.dot(t.at - o) - 2.0), 0.9) << u.dot(t.at - o);
    }
  }
  EXPECT_TRUE(label);
  EXPECT_TRUE(length);
  WriteFloorPlanDxf(plan, tmp / "plan.dxf");
  std::map<std::string, int> by_layer;
  for (const auto& e : ReadDxf(tmp / "plan.dxf").entities) ++by_layer[e.values.find(8)->second];
  EXPECT_EQ(by_layer["DOOR_OPENINGS"], 1);
  EXPECT_EQ(by_layer["DOORS"], 13);
}

}  // namespace
}  // namespace metricsfm
