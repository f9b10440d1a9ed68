// The procedural room: size and surface materials, then furniture groups placed without
// overlap (free-standing sets in the middle, cabinets, counters, beds and shelves against the
// walls, doors, windows and posters on them). Every object records the height of its defining
// surface, which is the ground truth the scale estimator is judged by.
#include <algorithm>
#include <cmath>

#include "layout.hpp"

namespace metricsfm::synth {

double DrawHeight(const HeightPrior& p, Rng& rng) {
  if (p.sd <= 0) return p.mean;
  for (int i = 0; i < 100; ++i) {
    const double h = rng.Normal(p.mean, p.sd);
    if (h >= p.lo && h <= p.hi) return h;
  }
  return std::clamp(p.mean, p.lo, p.hi);
}

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

Vector3d Rgb(double r, double g, double b) { return {r, g, b}; }

// A floor rectangle, for overlap tests.
struct Footprint {
  Vector2d center;
  Vector2d half;
  double yaw;
};

bool Overlap(const Footprint& a, const Footprint& b) {
  // Separating axis test for two rotated rectangles.
  const Vector2d axes[4] = {{std::cos(a.yaw), std::sin(a.yaw)}, {-std::sin(a.yaw), std::cos(a.yaw)},
                            {std::cos(b.yaw), std::sin(b.yaw)}, {-std::sin(b.yaw), std::cos(b.yaw)}};
  auto radius = [](const Footprint& f, const Vector2d& axis) {
    const Vector2d ux(std::cos(f.yaw), std::sin(f.yaw)), uy(-std::sin(f.yaw), std::cos(f.yaw));
    return f.half.x() * std::abs(ux.dot(axis)) + f.half.y() * std::abs(uy.dot(axis));
  };
  for (const auto& axis : axes)
    if (std::abs((a.center - b.center).dot(axis)) > radius(a, axis) + radius(b, axis)) return false;
  return true;
}

class Builder {
 public:
  Builder(const SynthConfig& cfg, Rng& rng, SynthScene& s) : cfg_(cfg), rng_(rng), s_(s) {}

  int AddMaterial(MaterialKind kind, const Vector3d& c1, const Vector3d& c2, double scale) {
    Material m;
    m.kind = kind;
    m.color = c1;
    m.color2 = c2;
    m.scale = scale;
    m.seed = static_cast<std::uint32_t>(rng_.Next());
    s_.materials.push_back(m);
    return static_cast<int>(s_.materials.size()) - 1;
  }

  int RandomWood() {
    const double t = rng_.Uniform();
    const Vector3d light = Rgb(0.62, 0.45, 0.28), dark = Rgb(0.33, 0.2, 0.12);
    const Vector3d base = light + (dark - light) * t;
    return AddMaterial(MaterialKind::kWood, base, base * 0.75, rng_.Uniform(0.08, 0.2));
  }
  int RandomFabric() {
    const Vector3d c(rng_.Uniform(0.15, 0.7), rng_.Uniform(0.15, 0.6), rng_.Uniform(0.15, 0.7));
    return AddMaterial(MaterialKind::kFabric, c, c * rng_.Uniform(0.6, 0.9), 0.1);
  }
  int Metal() { return AddMaterial(MaterialKind::kMetal, Vector3d::Constant(rng_.Uniform(0.25, 0.6)), Vector3d::Zero(), 0.1); }
  int Paper() { return AddMaterial(MaterialKind::kPaper, Vector3d::Zero(), Vector3d::Zero(), rng_.Uniform(0.05, 0.12)); }

  // Starts an object at floor position `p` with yaw; parts are given in its local frame.
  SceneObject& Begin(FurnitureClass cls, const Vector2d& p, double yaw, double top) {
    SceneObject o;
    o.cls = cls;
    o.top_height = top;
    o.position = Vector3d(p.x(), p.y(), 0);
    o.yaw = yaw;
    s_.objects.push_back(o);
    return s_.objects.back();
  }

  // A part from local min/max corners (x right, y forward/into the room, z up).
  void Part(const Vector3d& lo, const Vector3d& hi, int material, bool cylinder = false) {
    SceneObject& o = s_.objects.back();
    const Vector3d local_c = 0.5 * (lo + hi);
    const double c = std::cos(o.yaw), sn = std::sin(o.yaw);
    Box b;
    b.center = Vector3d(o.position.x() + c * local_c.x() - sn * local_c.y(),
                        o.position.y() + sn * local_c.x() + c * local_c.y(), local_c.z());
    b.half = 0.5 * (hi - lo);
    b.yaw = o.yaw;
    b.material = material;
    b.cylinder = cylinder;
    s_.boxes.push_back(b);
    o.boxes.push_back(static_cast<int>(s_.boxes.size()) - 1);
  }

  bool Reserve(const Footprint& f, double margin = 0.05) {
    // Inside the room with a margin.
    const double c = std::abs(std::cos(f.yaw)), sn = std::abs(std::sin(f.yaw));
    const double ex = f.half.x() * c + f.half.y() * sn, ey = f.half.x() * sn + f.half.y() * c;
    // Touching a wall is fine (wall items stand against it); crossing it is not.
    if (f.center.x() - ex < -1e-6 || f.center.x() + ex > s_.width + 1e-6) return false;
    if (f.center.y() - ey < -1e-6 || f.center.y() + ey > s_.depth + 1e-6) return false;
    Footprint grown = f;
    grown.half += Vector2d::Constant(margin);
    for (const auto& u : used_)
      if (Overlap(grown, u)) return false;
    used_.push_back(f);
    return true;
  }

  // A floor position against wall `w` (0: y = 0, 1: x = W, 2: y = D, 3: x = 0), `along` metres
  // from the wall's start, `depth` deep: centre and the yaw that turns local +y into the room.
  void WallPlace(int w, double along, double depth, Vector2d& center, double& yaw) const {
    switch (w) {
      case 0: center = {along, depth / 2}; yaw = 0; break;
      case 1: center = {s_.width - depth / 2, along}; yaw = M_PI / 2; break;
      case 2: center = {s_.width - along, s_.depth - depth / 2}; yaw = M_PI; break;
      default: center = {depth / 2, s_.depth - along}; yaw = -M_PI / 2; break;
    }
  }
  double WallLength(int w) const { return w % 2 == 0 ? s_.width : s_.depth; }

  // Reserves [a, b] along wall w for an item standing on the floor up to `top`. It may go
  // below a poster that hangs higher, not beside any other wall item.
  bool ReserveWall(int w, double a, double b, double top) {
    if (a < 0.05 || b > WallLength(w) - 0.05) return false;
    for (const auto& r : wall_used_)
      if (r.wall == w && a < r.b + 0.05 && b > r.a - 0.05 && (!r.poster || top > r.lo)) return false;
    wall_used_.push_back({w, a, b, 0.0, top, false});
    return true;
  }
  struct WallRange {
    int wall;
    double a, b;
    double lo, top;  // vertical extent
    bool poster;
  };

  // --- Furniture, in local frames. ---

  void Desk(const Vector2d& p, double yaw, double top, double w, double d, FurnitureClass cls) {
    Begin(cls, p, yaw, top);
    const int wood = RandomWood(), legs = rng_.Chance(0.5) ? Metal() : wood;
    const double t = 0.03;
    Part({-w / 2, -d / 2, top - t}, {w / 2, d / 2, top}, wood);
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        Part({sx * (w / 2 - 0.06) - 0.025, sy * (d / 2 - 0.06) - 0.025, 0}, {sx * (w / 2 - 0.06) + 0.025, sy * (d / 2 - 0.06) + 0.025, top - t}, legs);
    if (cfg_.distractors) Clutter(p, yaw, top, w, d);
  }

  // The room's outline, and for an L the full-height block in one corner that makes it one: a part
  // of the room (wall material, no object), whose two faces are walls, and which nothing may stand in.
  void Shape() {
    const double W = s_.width, D = s_.depth;
    s_.outline = {{0, 0}, {W, 0}, {W, D}, {0, D}};
    if (cfg_.room_shape != RoomShape::kL) return;
    const int corner = rng_.UniformInt(0, 3);
    const double bw = std::max(1.1, rng_.Uniform(0.3, 0.45) * W), bd = std::max(1.1, rng_.Uniform(0.3, 0.45) * D);
    const double x0 = corner == 1 || corner == 2 ? W - bw : 0, y0 = corner >= 2 ? D - bd : 0;
    Box block;
    block.center = Vector3d(x0 + bw / 2, y0 + bd / 2, s_.ceiling / 2);
    block.half = Vector3d(bw / 2, bd / 2, s_.ceiling / 2);
    block.material = s_.wall_material[corner];
    s_.boxes.push_back(block);
    s_.corner_block = static_cast<int>(s_.boxes.size()) - 1;
    used_.push_back({{x0 + bw / 2, y0 + bd / 2}, {bw / 2, bd / 2}, 0});
    // The stretches of the outer walls inside it (walls 0: y = 0, 1: x = W, 2: y = D, 3: x = 0).
    const double x1 = x0 + bw, y1 = y0 + bd;
    if (corner <= 1) wall_used_.push_back({0, x0, x1, 0, s_.ceiling, false});
    if (corner == 1 || corner == 2) wall_used_.push_back({1, y0, y1, 0, s_.ceiling, false});
    if (corner >= 2) wall_used_.push_back({2, W - x1, W - x0, 0, s_.ceiling, false});
    if (corner == 0 || corner == 3) wall_used_.push_back({3, D - y1, D - y0, 0, s_.ceiling, false});
    // The rectangle's corner replaced by the notch's three: on the side coming in, the inner corner, the side going out.
    const Vector2d in[4] = {{0, bd}, {W - bw, 0}, {W, D - bd}, {bw, D}};
    const Vector2d inner[4] = {{bw, bd}, {W - bw, bd}, {W - bw, D - bd}, {bw, D - bd}};
    const Vector2d out[4] = {{bw, 0}, {W, bd}, {W - bw, D}, {0, D - bd}};
    std::vector<Vector2d> outline;
    for (int k = 0; k < 4; ++k) {
      if (k != corner) {
        outline.push_back(s_.outline[static_cast<std::size_t>(k)]);
        continue;
      }
      outline.push_back(in[k]);
      outline.push_back(inner[k]);
      outline.push_back(out[k]);
    }
    s_.outline = outline;
  }

  // Books, boxes and laptops on a surface: horizontal surfaces at other heights.
  void Clutter(const Vector2d& p, double yaw, double top, double w, double d) {
    const int n = rng_.UniformInt(0, 3);
    for (int i = 0; i < n; ++i) {
      const double cw = rng_.Uniform(0.12, 0.4), cd = rng_.Uniform(0.1, 0.3), ch = rng_.Uniform(0.02, 0.25);
      const double lx = rng_.Uniform(-w / 2 + cw / 2, w / 2 - cw / 2), ly = rng_.Uniform(-d / 2 + cd / 2, d / 2 - cd / 2);
      const double c = std::cos(yaw), sn = std::sin(yaw);
      const Vector2d wp(p.x() + c * lx - sn * ly, p.y() + sn * lx + c * ly);
      Begin(FurnitureClass::kClutter, wp, yaw, top + ch);
      Part({-cw / 2, -cd / 2, top}, {cw / 2, cd / 2, top + ch}, rng_.Chance(0.3) ? Metal() : Paper());
    }
  }

  void Chair(const Vector2d& p, double yaw, double seat) {
    Begin(FurnitureClass::kChair, p, yaw, seat);
    const int wood = RandomWood(), cushion = rng_.Chance(0.5) ? RandomFabric() : wood;
    const double h = 0.21, t = 0.04;
    Part({-h, -h, seat - t}, {h, h, seat}, cushion);
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        Part({sx * (h - 0.03) - 0.018, sy * (h - 0.03) - 0.018, 0}, {sx * (h - 0.03) + 0.018, sy * (h - 0.03) + 0.018, seat - t}, wood);
    // Backrest at local -y.
    Part({-h, -h - 0.005, seat}, {h, -h + 0.025, seat + rng_.Uniform(0.35, 0.45)}, wood);
  }

  void OfficeChair(const Vector2d& p, double yaw, double seat) {
    Begin(FurnitureClass::kOfficeChair, p, yaw, seat);
    const int fabric = RandomFabric(), metal = Metal();
    Part({-0.24, -0.23, seat - 0.07}, {0.24, 0.23, seat}, fabric);
    Part({-0.03, -0.03, 0.08}, {0.03, 0.03, seat - 0.07}, metal, true);
    Part({-0.32, -0.025, 0.03}, {0.32, 0.025, 0.08}, metal);
    Part({-0.025, -0.32, 0.03}, {0.025, 0.32, 0.08}, metal);
    Part({-0.22, -0.28, seat + 0.05}, {0.22, -0.22, seat + rng_.Uniform(0.45, 0.6)}, fabric);
  }

  void Stool(const Vector2d& p, double yaw, double seat) {
    Begin(FurnitureClass::kStool, p, yaw, seat);
    const int wood = RandomWood();
    Part({-0.17, -0.17, seat - 0.04}, {0.17, 0.17, seat}, wood, true);
    for (int k = 0; k < 3; ++k) {
      const double a = k * 2 * M_PI / 3;
      const double x = 0.11 * std::cos(a), y = 0.11 * std::sin(a);
      Part({x - 0.015, y - 0.015, 0}, {x + 0.015, y + 0.015, seat - 0.04}, wood, true);
    }
  }

  void Sofa(const Vector2d& p, double yaw, double seat, double w, FurnitureClass cls = FurnitureClass::kSofa) {
    Begin(cls, p, yaw, seat);
    const int fabric = RandomFabric(), cushions = rng_.Chance(0.5) ? RandomFabric() : fabric;
    Part({-w / 2, -0.42, 0.05}, {w / 2, 0.42, seat - 0.12}, fabric);
    Part({-w / 2 + 0.16, -0.22, seat - 0.12}, {w / 2 - 0.16, 0.42, seat}, cushions);
    Part({-w / 2, -0.42, seat - 0.12}, {w / 2, -0.22, 0.82}, fabric);
    Part({-w / 2, -0.22, seat - 0.12}, {-w / 2 + 0.16, 0.42, 0.62}, fabric);
    Part({w / 2 - 0.16, -0.22, seat - 0.12}, {w / 2, 0.42, 0.62}, fabric);
  }

  void Bed(const Vector2d& p, double yaw, double top) {
    Begin(FurnitureClass::kBed, p, yaw, top);
    const int wood = RandomWood(), sheet = RandomFabric();
    Part({-0.8, -1.0, 0}, {0.8, 1.0, 0.3}, wood);
    Part({-0.78, -0.96, 0.3}, {0.78, 0.98, top}, sheet);
    Part({-0.8, -1.04, 0}, {0.8, -1.0, 1.0}, wood);
  }

  void Counter(const Vector2d& p, double yaw, double top, double len) {
    Begin(FurnitureClass::kCounter, p, yaw, top);
    const int body = RandomWood(), work = AddMaterial(MaterialKind::kTiles, Rgb(0.75, 0.74, 0.7), Rgb(0.4, 0.4, 0.4), 0.5);
    Part({-len / 2, -0.3, 0}, {len / 2, 0.24, 0.1}, Metal());
    Part({-len / 2, -0.3, 0.1}, {len / 2, 0.28, top - 0.04}, body);
    Part({-len / 2, -0.3, top - 0.04}, {len / 2, 0.32, top}, work);
    if (cfg_.distractors && rng_.Chance(0.7)) {
      // Upper cabinets: a distractor surface high on the wall.
      const double lo = rng_.Uniform(1.45, 1.6), hi = std::min(lo + 0.7, s_.ceiling - 0.05);
      Part({-len / 2, -0.3, lo}, {len / 2, 0.05, hi}, body);
    }
  }

  void CoffeeTable(const Vector2d& p, double yaw, double top) {
    Begin(FurnitureClass::kCoffeeTable, p, yaw, top);
    const int wood = RandomWood();
    Part({-0.5, -0.28, top - 0.04}, {0.5, 0.28, top}, wood);
    Part({-0.46, -0.24, 0}, {0.46, 0.24, 0.08}, wood);
    for (int sx : {-1, 1}) Part({sx * 0.44 - 0.03, -0.24, 0.08}, {sx * 0.44 + 0.03, 0.24, top - 0.04}, wood);
    if (cfg_.distractors) Clutter(p, yaw, top, 1.0, 0.56);
  }

  void Shelf(const Vector2d& p, double yaw, double w, double d, double height) {
    Begin(FurnitureClass::kShelf, p, yaw, height);
    const int wood = RandomWood();
    Part({-w / 2, -d / 2, 0}, {-w / 2 + 0.02, d / 2, height}, wood);
    Part({w / 2 - 0.02, -d / 2, 0}, {w / 2, d / 2, height}, wood);
    Part({-w / 2, -d / 2, 0}, {w / 2, -d / 2 + 0.01, height}, wood);
    double z = 0.05;
    while (z < height - 0.05) {
      Part({-w / 2 + 0.02, -d / 2, z}, {w / 2 - 0.02, d / 2, z + 0.02}, wood);
      // Books on the shelf.
      double x = -w / 2 + 0.03;
      const double gap = std::min(0.38, height - z - 0.04);
      while (x < w / 2 - 0.1 && gap > 0.1) {
        const double bw = rng_.Uniform(0.1, 0.35), bh = rng_.Uniform(0.12, std::max(0.13, gap - 0.02));
        if (rng_.Chance(0.75)) Part({x, -d / 2 + 0.02, z + 0.02}, {std::min(x + bw, w / 2 - 0.03), d / 2 - 0.03, z + 0.02 + bh}, Paper());
        x += bw + 0.01;
      }
      z += rng_.Uniform(0.3, 0.42);
    }
    Part({-w / 2, -d / 2, height - 0.02}, {w / 2, d / 2, height}, wood);
  }

  void Cabinet(const Vector2d& p, double yaw, double w, double d, double top,
               FurnitureClass cls = FurnitureClass::kCabinet) {
    Begin(cls, p, yaw, top);
    Part({-w / 2, -d / 2, 0}, {w / 2, d / 2, top}, RandomWood());
    if (cfg_.distractors) Clutter(p, yaw, top, w, d);
  }

  // Door leaf on wall w; the door opens into the room, so the floor in front stays free.
  bool Door(int w) {
    const double leaf_w = rng_.Uniform(0.8, 0.92), top = DrawHeight(cfg_.heights.door, rng_);
    if (top > s_.ceiling - 0.15) return false;
    const double along = rng_.Uniform(0.3 + leaf_w / 2, WallLength(w) - 0.3 - leaf_w / 2);
    if (!ReserveWall(w, along - leaf_w / 2 - 0.08, along + leaf_w / 2 + 0.08, s_.ceiling)) return false;
    Vector2d c;
    double yaw;
    WallPlace(w, along, 0.9, c, yaw);
    if (!Reserve({c, {leaf_w / 2 + 0.1, 0.45}, yaw}, 0.0)) {
      wall_used_.pop_back();
      return false;
    }
    WallPlace(w, along, 0.0, c, yaw);
    Begin(FurnitureClass::kDoor, c, yaw, top);
    const int leaf = rng_.Chance(0.6) ? RandomWood() : AddMaterial(MaterialKind::kPlaster, Rgb(0.9, 0.9, 0.88), Vector3d::Zero(), 0.1);
    const int frame = RandomWood(), handle = Metal();
    Part({-leaf_w / 2, 0.0, 0}, {leaf_w / 2, 0.035, top}, leaf);
    Part({-leaf_w / 2 - 0.07, 0.0, 0}, {-leaf_w / 2, 0.05, top + 0.07}, frame);
    Part({leaf_w / 2, 0.0, 0}, {leaf_w / 2 + 0.07, 0.05, top + 0.07}, frame);
    Part({-leaf_w / 2 - 0.07, 0.0, top}, {leaf_w / 2 + 0.07, 0.05, top + 0.07}, frame);
    const double hz = rng_.Uniform(0.95, 1.05);
    Part({leaf_w / 2 - 0.2, 0.035, hz - 0.015}, {leaf_w / 2 - 0.06, 0.09, hz + 0.015}, handle);
    return true;
  }

  bool Window(int w) {
    const double width = rng_.Uniform(0.9, 1.6), sill = DrawHeight(cfg_.heights.windowsill, rng_);
    const double top = std::min(sill + 1.3, s_.ceiling - 0.2);
    const double along = rng_.Uniform(0.3 + width / 2, WallLength(w) - 0.3 - width / 2);
    if (!ReserveWall(w, along - width / 2 - 0.1, along + width / 2 + 0.1, s_.ceiling)) return false;
    Vector2d c;
    double yaw;
    WallPlace(w, along, 0.0, c, yaw);
    Begin(FurnitureClass::kWindowsill, c, yaw, sill);
    const int glass = AddMaterial(MaterialKind::kGlass, Rgb(0.95, 0.97, 1.0), Vector3d::Zero(), 0.1);
    const int frame = AddMaterial(MaterialKind::kPlaster, Rgb(0.92, 0.92, 0.9), Vector3d::Zero(), 0.1);
    Part({-width / 2 - 0.05, 0.0, sill - 0.03}, {width / 2 + 0.05, rng_.Uniform(0.12, 0.2), sill}, frame);
    Part({-width / 2, 0.0, sill}, {width / 2, 0.01, top}, glass);
    Part({-width / 2 - 0.05, 0.0, sill}, {-width / 2, 0.05, top}, frame);
    Part({width / 2, 0.0, sill}, {width / 2 + 0.05, 0.05, top}, frame);
    Part({-width / 2 - 0.05, 0.0, top}, {width / 2 + 0.05, 0.05, top + 0.05}, frame);
    Part({-0.02, 0.0, sill}, {0.02, 0.03, top}, frame);
    return true;
  }

  void Poster(int w) {
    const double pw = rng_.Uniform(0.4, 1.1), ph = rng_.Uniform(0.3, 0.8);
    const double zc = rng_.Uniform(1.3, std::min(1.8, s_.ceiling - ph / 2 - 0.15));
    const double along = rng_.Uniform(0.2 + pw / 2, WallLength(w) - 0.2 - pw / 2);
    // Posters may hang above low furniture but not over doors, windows or shelves.
    for (const auto& r : wall_used_)
      if (r.wall == w && along - pw / 2 < r.b && along + pw / 2 > r.a && r.top > zc - ph / 2 && r.lo < zc + ph / 2) return;
    wall_used_.push_back({w, along - pw / 2, along + pw / 2, zc - ph / 2, zc + ph / 2, true});
    Vector2d c;
    double yaw;
    WallPlace(w, along, 0.0, c, yaw);
    Begin(FurnitureClass::kPicture, c, yaw, zc + ph / 2);
    const int m = AddMaterial(MaterialKind::kPoster, Vector3d::Zero(),
                              Vector3d(rng_.Uniform(0.6, 1), rng_.Uniform(0.6, 1), rng_.Uniform(0.6, 1)), std::max(pw, ph));
    Part({-pw / 2, 0.0, zc - ph / 2}, {pw / 2, 0.008, zc + ph / 2}, m);
  }

  void WallDetails() {
    const int board = RandomWood();
    const double h = rng_.Uniform(0.06, 0.12);
    for (int w = 0; w < 4; ++w) {
      // The stretch of the wall in the room: an L's corner block covers one end of two walls.
      double from = 0, to = WallLength(w);
      for (const auto& r : wall_used_) {
        if (r.wall != w) continue;
        if (r.a <= 1e-9) from = r.b;
        else to = r.a;
      }
      Vector2d c;
      double yaw;
      WallPlace(w, (from + to) / 2, 0.0, c, yaw);
      Begin(FurnitureClass::kClutter, c, yaw, h);
      Part({-(to - from) / 2 + 0.015, 0.0, 0}, {(to - from) / 2 - 0.015, 0.015, h}, board);
      const int sockets = rng_.UniformInt(1, 3);
      const int plate = AddMaterial(MaterialKind::kPlaster, Rgb(0.97, 0.97, 0.95), Vector3d::Zero(), 0.1);
      for (int k = 0; k < sockets; ++k) {
        const double along = rng_.Uniform(0.3, WallLength(w) - 0.3);
        const double z = rng_.Chance(0.6) ? rng_.Uniform(0.25, 0.35) : rng_.Uniform(1.0, 1.15);
        if (along < from + 0.1 || along > to - 0.1) continue;  // behind the block
        WallPlace(w, along, 0.0, c, yaw);
        Begin(FurnitureClass::kClutter, c, yaw, z + 0.04);
        Part({-0.04, 0.0, z - 0.04}, {0.04, 0.012, z + 0.04}, plate);
        Part({-0.012, 0.012, z - 0.012}, {0.012, 0.016, z + 0.012}, Metal());
      }
    }
    BlockSkirting(board, h);
  }

  // The L's corner block gets the skirting of the walls it is part of, along its two faces.
  void BlockSkirting(int board, double h) {
    if (s_.corner_block < 0) return;
    const Box& b = s_.boxes[static_cast<std::size_t>(s_.corner_block)];
    const Vector2d lo = b.center.head<2>() - b.half.head<2>(), hi = b.center.head<2>() + b.half.head<2>();
    const bool at_x0 = lo.x() <= 1e-9, at_y0 = lo.y() <= 1e-9;
    const double x = at_x0 ? hi.x() : lo.x(), y = at_y0 ? hi.y() : lo.y();
    // Facing +x or -x (yaw turning local +y into the room), then +y or -y.
    const struct {
      Vector2d centre;
      double yaw, length;
    } faces[2] = {{{x, b.center.y()}, at_x0 ? -M_PI / 2 : M_PI / 2, hi.y() - lo.y()},
                  {{b.center.x(), y}, at_y0 ? 0.0 : M_PI, hi.x() - lo.x()}};
    for (const auto& f : faces) {
      Begin(FurnitureClass::kClutter, f.centre, f.yaw, h);
      Part({-f.length / 2 + 0.015, 0.0, 0}, {f.length / 2 - 0.015, 0.015, h}, board);
    }
  }

  // --- Groups. ---

  bool DeskSet() {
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

  bool DiningSet() {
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

  // A sofa (or, `lounge`, a low armchair no standard fixes) with a coffee table in front.
  bool Lounge(bool lounge = false) {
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

  bool Bedroom() {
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

  bool Kitchen() {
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

  // A free stretch of some wall for a w x d box up to `top`, reserved: its centre and yaw.
  bool ReserveAgainstWall(double w, double d, double top, Vector2d& c, double& yaw) {
    for (int attempt = 0; attempt < 40; ++attempt) {
      const int wi = rng_.UniformInt(0, 3);
      if (WallLength(wi) < w + 0.3) continue;
      const double along = rng_.Uniform(w / 2 + 0.1, WallLength(wi) - w / 2 - 0.1);
      if (!ReserveWall(wi, along - w / 2, along + w / 2, top)) continue;
      WallPlace(wi, along, d, c, yaw);
      if (!Reserve({c, {w / 2, d / 2}, yaw})) { wall_used_.pop_back(); continue; }
      return true;
    }
    return false;
  }

  // A low sideboard or TV cabinet against a wall: a top at no standard height.
  bool Sideboard() {
    const double w = rng_.Uniform(1.2, 1.9), d = rng_.Uniform(0.4, 0.5), top = DrawHeight(cfg_.heights.sideboard, rng_);
    Vector2d c;
    double yaw;
    if (!ReserveAgainstWall(w, d, top, c, yaw)) return false;
    Cabinet(c, yaw, w, d, top, FurnitureClass::kSideboard);
    return true;
  }

  bool ShelfOrCabinet() {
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

  std::vector<Footprint> used_;
  std::vector<WallRange> wall_used_;

 private:
  const SynthConfig& cfg_;
  Rng& rng_;
  SynthScene& s_;
};

// The furniture groups of `cfg.room_kind`.
void PlaceGroups(const SynthConfig& cfg, Rng& rng, const SynthScene& s, Builder& b) {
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

void GenerateLayout(const SynthConfig& cfg, Rng& rng, SynthScene& s) {
  s.width = rng.Uniform(cfg.min_width, cfg.max_width);
  s.depth = rng.Uniform(cfg.min_width, cfg.max_width);
  s.ceiling = rng.Uniform(cfg.min_ceiling, cfg.max_ceiling);
  Builder b(cfg, rng, s);

  // Surfaces of the room.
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

  b.Shape();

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

}  // namespace metricsfm::synth
