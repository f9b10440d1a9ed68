// The procedural room: size and surface materials, then furniture groups placed without
// overlap (free-standing sets in the middle, cabinets, counters, beds and shelves against the
// walls, doors, windows and posters on them). Every object records the height of its defining
// surface, which is the ground truth the scale estimator is judged by.
#include <algorithm>
#include <cmath>

#include "layout.hpp"
#include "layout_builder.hpp"

namespace metricsfm::synth {

double DrawHeight(const HeightPrior& p, Rng& rng) {
  if (p.sd <= 0) return p.mean;
  for (int i = 0; i < 100; ++i) {
    const double h = rng.Normal(p.mean, p.sd);
    if (h >= p.lo && h <= p.hi) return h;
  }
  return std::clamp(p.mean, p.lo, p.hi);
}

bool LayoutBuilder::DeskSet() {
  const double w = rng_.Uniform(1.1, 1.6), d = rng_.Uniform(0.6, 0.8);
  const double top = DrawHeight(cfg_.heights.desk, rng_);
  for (int attempt = 0; attempt < 40; ++attempt) {
    Vector2d c;
    double yaw;
    const bool wall = rng_.Chance(0.6);
    if (wall) {
      const int wi = rng_.UniformInt(0, 3);
      if (WallLength(wi) < w + 0.3) continue;
      WallPlace(wi, rng_.Uniform(w / 2 + 0.1, WallLength(wi) - w / 2 - 0.1), d + 0.02, c, yaw);  // back 1 cm off the wall
    } else {
      c = {rng_.Uniform(1, s_.width - 1), rng_.Uniform(1, s_.depth - 1)};
      yaw = rng_.Uniform(-M_PI, M_PI);
    }
    // Desk plus the chair's space in front of it (local +y).
    const Vector2d fwd(-std::sin(yaw), std::cos(yaw));
    const Footprint desk{c, {w / 2, d / 2}, yaw};
    const Footprint chair{c + fwd * (d / 2 + 0.45), {0.35, 0.33}, yaw};  // clear of the desk's margin
    if (!Reserve(desk)) continue;
    if (!Reserve(chair)) { used_.pop_back(); continue; }
    Desk(c, yaw, top, w, d, FurnitureClass::kDesk);
    const Vector2d cp = c + fwd * (d / 2 + rng_.Uniform(0.2, 0.4));
    const double cyaw = yaw + M_PI + rng_.Uniform(-0.5, 0.5);  // facing the desk
    if (rng_.Chance(0.6)) OfficeChair(cp, cyaw, DrawHeight(cfg_.heights.office_chair, rng_));
    else Chair(cp, cyaw, DrawHeight(cfg_.heights.chair, rng_));
    return true;
  }
  return false;
}

bool LayoutBuilder::DiningSet() {
  const double w = rng_.Uniform(1.2, 1.8), d = rng_.Uniform(0.8, 1.0);
  const double top = DrawHeight(cfg_.heights.table, rng_);
  const double seat = DrawHeight(cfg_.heights.chair, rng_);  // one set of chairs, one height
  for (int attempt = 0; attempt < 40; ++attempt) {
    const Vector2d c(rng_.Uniform(1.2, s_.width - 1.2), rng_.Uniform(1.2, s_.depth - 1.2));
    const double yaw = rng_.Chance(0.7) ? 0 : rng_.Uniform(-M_PI, M_PI);
    if (!Reserve({c, {w / 2 + 0.55, d / 2 + 0.55}, yaw})) continue;
    Desk(c, yaw, top, w, d, FurnitureClass::kTable);
    const int per_side = w > 1.5 ? 3 : 2;
    const double cs = std::cos(yaw), sn = std::sin(yaw);
    for (int side : {-1, 1})
      for (int k = 0; k < per_side; ++k) {
        if (!rng_.Chance(0.8)) continue;
        const double lx = (k + 0.5) * w / per_side - w / 2, ly = side * (d / 2 + rng_.Uniform(0.12, 0.3));
        const Vector2d cp(c.x() + cs * lx - sn * ly, c.y() + sn * lx + cs * ly);
        Chair(cp, yaw + (side > 0 ? M_PI : 0) + rng_.Uniform(-0.25, 0.25), seat);
      }
    return true;
  }
  return false;
}

bool LayoutBuilder::Lounge(bool lounge) {
  const double w = lounge ? rng_.Uniform(0.8, 1.0) : rng_.Uniform(1.6, 2.3);
  const double seat = DrawHeight(lounge ? cfg_.heights.lounge_chair : cfg_.heights.sofa, rng_);
  for (int attempt = 0; attempt < 40; ++attempt) {
    const int wi = rng_.UniformInt(0, 3);
    if (WallLength(wi) < w + 0.4) continue;
    const double along = rng_.Uniform(w / 2 + 0.15, WallLength(wi) - w / 2 - 0.15);
    Vector2d c;
    double yaw;
    WallPlace(wi, along, 0.86, c, yaw);
    const Vector2d fwd(-std::sin(yaw), std::cos(yaw));
    if (!Reserve({c, {w / 2, 0.43}, yaw})) continue;
    Sofa(c, yaw, seat, w, lounge ? FurnitureClass::kLoungeChair : FurnitureClass::kSofa);
    if (rng_.Chance(0.8)) {
      const Vector2d tc = c + fwd * rng_.Uniform(0.9, 1.1);
      if (Reserve({tc, {0.5, 0.28}, yaw})) CoffeeTable(tc, yaw, DrawHeight(cfg_.heights.coffee_table, rng_));
    }
    return true;
  }
  return false;
}

bool LayoutBuilder::Bedroom() {
  const double top = DrawHeight(cfg_.heights.bed, rng_);
  for (int attempt = 0; attempt < 40; ++attempt) {
    const int wi = rng_.UniformInt(0, 3);
    if (WallLength(wi) < 2.2) continue;
    Vector2d c;
    double yaw;
    WallPlace(wi, rng_.Uniform(0.95, WallLength(wi) - 0.95), 2.08, c, yaw);
    if (!Reserve({c, {0.8, 1.04}, yaw})) continue;
    Bed(c, yaw, top);
    return true;
  }
  return false;
}

bool LayoutBuilder::Kitchen() {
  const double top = DrawHeight(cfg_.heights.counter, rng_);
  for (int attempt = 0; attempt < 40; ++attempt) {
    const int wi = rng_.UniformInt(0, 3);
    const double len = std::min(rng_.Uniform(1.4, 3.2), WallLength(wi) - 0.4);
    if (len < 1.0) continue;
    const double along = rng_.Uniform(len / 2 + 0.1, WallLength(wi) - len / 2 - 0.1);
    if (!ReserveWall(wi, along - len / 2, along + len / 2, 2.2)) continue;
    Vector2d c;
    double yaw;
    WallPlace(wi, along, 0.64, c, yaw);
    if (!Reserve({c, {len / 2, 0.32}, yaw})) { wall_used_.pop_back(); continue; }
    Counter(c, yaw, top, len);
    // Stools in front of the counter are seats at chair height.
    if (rng_.Chance(0.5)) {
      const Vector2d fwd(-std::sin(yaw), std::cos(yaw)), side(std::cos(yaw), std::sin(yaw));
      for (int k = 0; k < 2; ++k) {
        const Vector2d sp = c + fwd * 0.75 + side * ((k - 0.5) * 0.7);
        if (Reserve({sp, {0.18, 0.18}, 0})) Stool(sp, 0, DrawHeight(cfg_.heights.stool, rng_));
      }
    }
    return true;
  }
  return false;
}

bool LayoutBuilder::Sideboard() {
  const double w = rng_.Uniform(1.2, 1.9), d = rng_.Uniform(0.4, 0.5), top = DrawHeight(cfg_.heights.sideboard, rng_);
  Vector2d c;
  double yaw;
  if (!ReserveAgainstWall(w, d, top, c, yaw)) return false;
  Cabinet(c, yaw, w, d, top, FurnitureClass::kSideboard);
  return true;
}

bool LayoutBuilder::ShelfOrCabinet() {
  const bool shelf = rng_.Chance(0.5);
  const double w = rng_.Uniform(0.6, 1.2), d = shelf ? rng_.Uniform(0.28, 0.4) : rng_.Uniform(0.4, 0.55);
  const double h = shelf ? rng_.Uniform(1.2, std::min(2.1, s_.ceiling - 0.2)) : rng_.Uniform(0.55, 1.15);
  Vector2d c;
  double yaw;
  if (!ReserveAgainstWall(w, d, h, c, yaw)) return false;
  if (shelf) Shelf(c, yaw, w, d, h);
  else Cabinet(c, yaw, w, d, h);
  return true;
}

namespace {

// The furniture groups of `cfg.room_kind`.
void PlaceGroups(const SynthConfig& cfg, Rng& rng, const SynthScene& s, LayoutBuilder& b) {
  const double area = s.width * s.depth;
  const int groups = cfg.furniture_groups > 0 ? cfg.furniture_groups : std::clamp(static_cast<int>(area / 5.0), 2, 8);
  auto repeat = [](int n, const auto& place) {
    for (int i = 0, tries = 0; i < n && tries < 3 * n; ++tries)
      if (place()) ++i;
  };
  switch (cfg.room_kind) {
    case RoomKind::kOffice: repeat(std::max(2, groups), [&] { return b.DeskSet(); }); return;
    case RoomKind::kMeeting: repeat(rng.UniformInt(1, 2), [&] { return b.DiningSet(); }); return;
    case RoomKind::kKitchenDiner:
      repeat(1, [&] { return b.Kitchen(); });
      repeat(1, [&] { return b.DiningSet(); });
      return;
    case RoomKind::kLiving:
      repeat(1, [&] { return b.Lounge(); });
      if (rng.Chance(0.5)) repeat(1, [&] { return b.Lounge(true); });
      repeat(rng.UniformInt(1, 2), [&] { return b.Sideboard(); });
      return;
    case RoomKind::kBedroom:
      repeat(1, [&] { return b.Bedroom(); });
      if (rng.Chance(0.6)) repeat(1, [&] { return b.DeskSet(); });
      repeat(1, [&] { return b.Sideboard(); });
      return;
    case RoomKind::kSparse: repeat(1, [&] { return b.DeskSet(); }); return;
    case RoomKind::kNonStandard:
      repeat(rng.UniformInt(1, 2), [&] { return b.Lounge(true); });
      repeat(rng.UniformInt(1, 2), [&] { return b.Sideboard(); });
      return;
    case RoomKind::kMixed:
    case RoomKind::kCluttered: break;
  }
  // Mixed: every room gets a desk or a table with seats (the evidence the method relies on), then
  // a mix by floor area.
  for (int tries = 0; tries < 10; ++tries)
    if (rng.Chance(0.6) ? b.DeskSet() : b.DiningSet()) break;
  bool kitchen = false, bed = false;
  for (int g = 1; g < groups; ++g) {
    const double r = rng.Uniform();
    if (r < 0.35) b.DeskSet();
    else if (r < 0.5) b.DiningSet();
    else if (r < 0.65) b.Lounge();
    else if (r < 0.8 && !kitchen) kitchen = b.Kitchen();
    else if (r < 0.9 && !bed && area > 14) bed = b.Bedroom();
    else b.DeskSet();
  }
}

}  // namespace

Vector3d RoomSurfaces(Rng& rng, SynthScene& s, LayoutBuilder& b) {
  const int floor_kind = rng.UniformInt(0, 2);
  if (floor_kind == 0) s.floor_material = b.RandomWood();
  else if (floor_kind == 1)
    s.floor_material = b.AddMaterial(MaterialKind::kTiles, Vector3d(rng.Uniform(0.5, 0.85), rng.Uniform(0.5, 0.8), rng.Uniform(0.45, 0.75)),
                                     Vector3d::Constant(0.5), rng.Uniform(0.3, 0.6));
  else
    s.floor_material = b.AddMaterial(MaterialKind::kCarpet, Vector3d(rng.Uniform(0.2, 0.6), rng.Uniform(0.2, 0.5), rng.Uniform(0.2, 0.5)),
                                     Vector3d(rng.Uniform(0.2, 0.6), rng.Uniform(0.2, 0.5), rng.Uniform(0.2, 0.5)), 0.1);
  const Vector3d paint(rng.Uniform(0.75, 0.95), rng.Uniform(0.72, 0.93), rng.Uniform(0.68, 0.9));
  for (int w = 0; w < 4; ++w) {
    const bool accent = rng.Chance(0.15);
    s.wall_material[w] = b.AddMaterial(MaterialKind::kPlaster,
                                       accent ? Vector3d(rng.Uniform(0.3, 0.8), rng.Uniform(0.3, 0.8), rng.Uniform(0.3, 0.8)) : paint,
                                       Vector3d::Zero(), 0.1);
  }
  s.ceiling_material = b.AddMaterial(MaterialKind::kPlaster, Vector3d::Constant(0.93), Vector3d::Zero(), 0.1);
  return paint;
}

void FurnishRoom(const SynthConfig& cfg, Rng& rng, SynthScene& s, LayoutBuilder& b) {
  // Skirting boards along every wall and a few sockets and switches: the small details on
  // otherwise bare walls that a real room has.
  if (cfg.distractors) b.WallDetails();

  // Doors and windows first: they fix what may stand against the walls.
  const int doors = rng.UniformInt(1, 2);
  for (int i = 0, tries = 0; i < doors && tries < 20; ++tries)
    if (b.Door(rng.UniformInt(0, 3))) ++i;
  if (cfg.distractors) {
    const int windows = rng.UniformInt(0, 2);
    for (int i = 0, tries = 0; i < windows && tries < 20; ++tries)
      if (b.Window(rng.UniformInt(0, 3))) ++i;
  }

  PlaceGroups(cfg, rng, s, b);
  if (cfg.distractors) {
    const int storage = cfg.room_kind == RoomKind::kCluttered ? rng.UniformInt(4, 7) : rng.UniformInt(1, 3);
    for (int i = 0; i < storage; ++i) b.ShelfOrCabinet();
    // Pictures: one try on every wall, then a few more anywhere.
    for (int w = 0; w < 4; ++w) b.Poster(w);
    const int posters = rng.UniformInt(1, 4);
    for (int i = 0; i < posters; ++i) b.Poster(rng.UniformInt(0, 3));
  }
}

void GenerateLayout(const SynthConfig& cfg, Rng& rng, SynthScene& s) {
  s.width = rng.Uniform(cfg.min_width, cfg.max_width);
  s.depth = rng.Uniform(cfg.min_width, cfg.max_width);
  s.ceiling = rng.Uniform(cfg.min_ceiling, cfg.max_ceiling);
  LayoutBuilder b(cfg, rng, s);
  RoomSurfaces(rng, s, b);
  b.Shape();
  FurnishRoom(cfg, rng, s, b);
}

}  // namespace metricsfm::synth
