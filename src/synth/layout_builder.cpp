// The layout builder's room: its shape (an L's corner block), materials, the floor and wall space
// that furniture, doors, windows and posters reserve, and the wall items themselves.
#include <algorithm>
#include <cmath>

#include "layout.hpp"
#include "layout_builder.hpp"

namespace metricsfm::synth {

bool Overlap(const Footprint& a, const Footprint& b) {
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

int LayoutBuilder::AddMaterial(MaterialKind kind, const Vector3d& c1, const Vector3d& c2, double scale) {
  Material m;
  m.kind = kind;
  m.color = c1;
  m.color2 = c2;
  m.scale = scale;
  m.seed = static_cast<std::uint32_t>(rng_.Next());
  s_.materials.push_back(m);
  return static_cast<int>(s_.materials.size()) - 1;
}

int LayoutBuilder::RandomWood() {
  const double t = rng_.Uniform();
  const Vector3d light = Rgb(0.62, 0.45, 0.28), dark = Rgb(0.33, 0.2, 0.12);
  const Vector3d base = light + (dark - light) * t;
  return AddMaterial(MaterialKind::kWood, base, base * 0.75, rng_.Uniform(0.08, 0.2));
}

int LayoutBuilder::RandomFabric() {
  const Vector3d c(rng_.Uniform(0.15, 0.7), rng_.Uniform(0.15, 0.6), rng_.Uniform(0.15, 0.7));
  return AddMaterial(MaterialKind::kFabric, c, c * rng_.Uniform(0.6, 0.9), 0.1);
}

SceneObject& LayoutBuilder::Begin(FurnitureClass cls, const Vector2d& p, double yaw, double top) {
  SceneObject o;
  o.cls = cls;
  o.top_height = top;
  o.position = Vector3d(p.x(), p.y(), 0);
  o.yaw = yaw;
  s_.objects.push_back(o);
  return s_.objects.back();
}

void LayoutBuilder::Part(const Vector3d& lo, const Vector3d& hi, int material, bool cylinder) {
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

bool LayoutBuilder::Reserve(const Footprint& f, double margin) {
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

void LayoutBuilder::WallPlace(int w, double along, double depth, Vector2d& center, double& yaw) const {
  switch (w) {
    case 0: center = {along, depth / 2}; yaw = 0; break;
    case 1: center = {s_.width - depth / 2, along}; yaw = M_PI / 2; break;
    case 2: center = {s_.width - along, s_.depth - depth / 2}; yaw = M_PI; break;
    default: center = {depth / 2, s_.depth - along}; yaw = -M_PI / 2; break;
  }
}

bool LayoutBuilder::ReserveWall(int w, double a, double b, double top) {
  if (a < 0.05 || b > WallLength(w) - 0.05) return false;
  if (CrossesOpening(w, a, b, 0.05)) return false;
  for (const auto& r : wall_used_)
    if (r.wall == w && a < r.b + 0.05 && b > r.a - 0.05 && (!r.poster || top > r.lo)) return false;
  wall_used_.push_back({w, a, b, 0.0, top, false});
  return true;
}

bool LayoutBuilder::CrossesOpening(int w, double a, double b, double margin) const {
  for (const auto& r : openings_)
    if (r.wall == w && a < r.b + margin && b > r.a - margin) return true;
  return false;
}

void LayoutBuilder::Opening(int w, double a, double b, double clear) {
  openings_.push_back({w, a, b, 0.0, s_.ceiling, false});
  // The clear zone, 10 cm wider and deeper than asked: parts reach a little past what their group
  // reserves (a chair pulled out), and the zone must stay free of every part.
  Vector2d c;
  double yaw;
  WallPlace(w, (a + b) / 2, clear + 0.1, c, yaw);
  used_.push_back({c, {(b - a) / 2 + 0.1, (clear + 0.1) / 2}, yaw});
}

void LayoutBuilder::Shape() {
  const double W = s_.width, D = s_.depth;
  s_.outline = {{0, 0}, {W, 0}, {W, D}, {0, D}};
  if (cfg_.room_shape == RoomShape::kL) LCorner();
  if (cfg_.room_shape == RoomShape::kChamfer) ChamferCorner();
}

void LayoutBuilder::LCorner() {
  const double W = s_.width, D = s_.depth;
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

void LayoutBuilder::ChamferCorner() {
  const int corner = rng_.UniformInt(0, 3);
  const double leg_x = rng_.Uniform(0.8, std::max(0.8, std::min(1.8, 0.4 * s_.width)));
  const double leg_y = rng_.Uniform(0.8, std::max(0.8, std::min(1.8, 0.4 * s_.depth)));
  // Wall k runs from corner k to corner k + 1 (counter-clockwise); the cut's ends lie on the wall
  // coming in and the wall going out, and the room is on the left of the face between them.
  const std::size_t k = static_cast<std::size_t>(corner);
  const Vector2d c = s_.outline[k], prev = s_.outline[(k + 3) % 4], next = s_.outline[(k + 1) % 4];
  auto leg = [&](const Vector2d& to) { return std::abs(to.x() - c.x()) > 1e-9 ? leg_x : leg_y; };
  const Vector2d from = c + leg(prev) * (prev - c).normalized(), to = c + leg(next) * (next - c).normalized();
  const Vector2d t = (to - from).normalized(), n(-t.y(), t.x());
  const double length = (to - from).norm(), depth = std::abs(n.dot(c - from)) + 0.3;
  // The block reaches past the cut's ends and behind the corner, into the walls: only its face shows.
  Box block;
  const Vector2d centre = 0.5 * (from + to) - 0.5 * depth * n;
  block.center = Vector3d(centre.x(), centre.y(), s_.ceiling / 2);
  block.half = Vector3d(length / 2 + 0.4, depth / 2, s_.ceiling / 2);
  block.yaw = std::atan2(t.y(), t.x());
  block.material = s_.wall_material[k];
  s_.boxes.push_back(block);
  s_.corner_block = static_cast<int>(s_.boxes.size()) - 1;
  used_.push_back({centre, block.half.head<2>(), block.yaw});
  const int in_wall = (corner + 3) % 4;
  wall_used_.push_back({in_wall, WallLength(in_wall) - leg(prev) - 0.1, WallLength(in_wall), 0, s_.ceiling, false});
  wall_used_.push_back({corner, 0, leg(next) + 0.1, 0, s_.ceiling, false});
  std::vector<Vector2d> outline;
  for (std::size_t j = 0; j < 4; ++j) {
    if (j != k) {
      outline.push_back(s_.outline[j]);
      continue;
    }
    outline.push_back(from);
    outline.push_back(to);
  }
  s_.outline = outline;
}

bool LayoutBuilder::Door(int w) {
  if (interior_[w]) return false;  // a flat's partition: its doorway is the way through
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

bool LayoutBuilder::Window(int w) {
  if (interior_[w]) return false;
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

void LayoutBuilder::Poster(int w) {
  const double pw = rng_.Uniform(0.4, 1.1), ph = rng_.Uniform(0.3, 0.8);
  const double zc = rng_.Uniform(1.3, std::min(1.8, s_.ceiling - ph / 2 - 0.15));
  const double along = rng_.Uniform(0.2 + pw / 2, WallLength(w) - 0.2 - pw / 2);
  // Posters may hang above low furniture but not over doors, windows or shelves.
  if (CrossesOpening(w, along - pw / 2, along + pw / 2, 0.05)) return;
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

void LayoutBuilder::WallDetails() {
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
    // A flat's doorways break the board; one room has none and keeps its one board per wall.
    std::vector<std::pair<double, double>> runs{{from, to}};
    for (const auto& r : openings_)
      for (std::size_t k = 0; k < runs.size(); ++k)
        if (r.wall == w && runs[k].first <= r.a && r.b <= runs[k].second) {
          runs.insert(runs.begin() + static_cast<std::ptrdiff_t>(k) + 1, {r.b, runs[k].second});
          runs[k].second = r.a;
          break;
        }
    for (const auto& [a, b] : runs) {
      if (b - a < 0.05) continue;
      WallPlace(w, (a + b) / 2, 0.0, c, yaw);
      Begin(FurnitureClass::kClutter, c, yaw, h);
      Part({-(b - a) / 2 + 0.015, 0.0, 0}, {(b - a) / 2 - 0.015, 0.015, h}, board);
    }
    const int sockets = rng_.UniformInt(1, 3);
    const int plate = AddMaterial(MaterialKind::kPlaster, Rgb(0.97, 0.97, 0.95), Vector3d::Zero(), 0.1);
    for (int k = 0; k < sockets; ++k) {
      const double along = rng_.Uniform(0.3, WallLength(w) - 0.3);
      const double z = rng_.Chance(0.6) ? rng_.Uniform(0.25, 0.35) : rng_.Uniform(1.0, 1.15);
      if (along < from + 0.1 || along > to - 0.1) continue;  // behind the block
      if (CrossesOpening(w, along - 0.04, along + 0.04, 0.1)) continue;
      WallPlace(w, along, 0.0, c, yaw);
      Begin(FurnitureClass::kClutter, c, yaw, z + 0.04);
      Part({-0.04, 0.0, z - 0.04}, {0.04, 0.012, z + 0.04}, plate);
      Part({-0.012, 0.012, z - 0.012}, {0.012, 0.016, z + 0.012}, Metal());
    }
  }
  BlockSkirting(board, h);
}

void LayoutBuilder::BlockSkirting(int board, double h) {
  if (s_.corner_block < 0) return;
  const Box& b = s_.boxes[static_cast<std::size_t>(s_.corner_block)];
  if (b.yaw != 0) {  // a chamfer: its one face towards the room (local +y), between the outer walls
    const Vector2d t(std::cos(b.yaw), std::sin(b.yaw)), n(-t.y(), t.x());
    const double length = 2 * (b.half.x() - 0.4);
    Begin(FurnitureClass::kClutter, b.center.head<2>() + b.half.y() * n, b.yaw, h);
    Part({-length / 2 + 0.015, 0.0, 0}, {length / 2 - 0.015, 0.015, h}, board);
    return;
  }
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

bool LayoutBuilder::ReserveAgainstWall(double w, double d, double top, Vector2d& c, double& yaw) {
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

}  // namespace metricsfm::synth
