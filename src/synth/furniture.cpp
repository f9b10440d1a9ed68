// The furniture pieces, each from boxes in its local frame (x right, y into the room, z up), its
// defining surface's height recorded as the object's top: the truth the scale is judged by.
#include <algorithm>
#include <cmath>

#include "layout_builder.hpp"

namespace metricsfm::synth {

void LayoutBuilder::Desk(const Vector2d& p, double yaw, double top, double w, double d, FurnitureClass cls) {
  Begin(cls, p, yaw, top);
  const int wood = RandomWood(), legs = rng_.Chance(0.5) ? Metal() : wood;
  const double t = 0.03;
  Part({-w / 2, -d / 2, top - t}, {w / 2, d / 2, top}, wood);
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      Part({sx * (w / 2 - 0.06) - 0.025, sy * (d / 2 - 0.06) - 0.025, 0}, {sx * (w / 2 - 0.06) + 0.025, sy * (d / 2 - 0.06) + 0.025, top - t}, legs);
  if (cfg_.distractors) Clutter(p, yaw, top, w, d);
}

void LayoutBuilder::Clutter(const Vector2d& p, double yaw, double top, double w, double d) {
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

void LayoutBuilder::Chair(const Vector2d& p, double yaw, double seat) {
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

void LayoutBuilder::OfficeChair(const Vector2d& p, double yaw, double seat) {
  Begin(FurnitureClass::kOfficeChair, p, yaw, seat);
  const int fabric = RandomFabric(), metal = Metal();
  Part({-0.24, -0.23, seat - 0.07}, {0.24, 0.23, seat}, fabric);
  Part({-0.03, -0.03, 0.08}, {0.03, 0.03, seat - 0.07}, metal, true);
  Part({-0.32, -0.025, 0.03}, {0.32, 0.025, 0.08}, metal);
  Part({-0.025, -0.32, 0.03}, {0.025, 0.32, 0.08}, metal);
  Part({-0.22, -0.28, seat + 0.05}, {0.22, -0.22, seat + rng_.Uniform(0.45, 0.6)}, fabric);
}

void LayoutBuilder::Stool(const Vector2d& p, double yaw, double seat) {
  Begin(FurnitureClass::kStool, p, yaw, seat);
  const int wood = RandomWood();
  Part({-0.17, -0.17, seat - 0.04}, {0.17, 0.17, seat}, wood, true);
  for (int k = 0; k < 3; ++k) {
    const double a = k * 2 * M_PI / 3;
    const double x = 0.11 * std::cos(a), y = 0.11 * std::sin(a);
    Part({x - 0.015, y - 0.015, 0}, {x + 0.015, y + 0.015, seat - 0.04}, wood, true);
  }
}

void LayoutBuilder::Sofa(const Vector2d& p, double yaw, double seat, double w, FurnitureClass cls) {
  Begin(cls, p, yaw, seat);
  const int fabric = RandomFabric(), cushions = rng_.Chance(0.5) ? RandomFabric() : fabric;
  Part({-w / 2, -0.42, 0.05}, {w / 2, 0.42, seat - 0.12}, fabric);
  Part({-w / 2 + 0.16, -0.22, seat - 0.12}, {w / 2 - 0.16, 0.42, seat}, cushions);
  Part({-w / 2, -0.42, seat - 0.12}, {w / 2, -0.22, 0.82}, fabric);
  Part({-w / 2, -0.22, seat - 0.12}, {-w / 2 + 0.16, 0.42, 0.62}, fabric);
  Part({w / 2 - 0.16, -0.22, seat - 0.12}, {w / 2, 0.42, 0.62}, fabric);
}

void LayoutBuilder::Bed(const Vector2d& p, double yaw, double top) {
  Begin(FurnitureClass::kBed, p, yaw, top);
  const int wood = RandomWood(), sheet = RandomFabric();
  Part({-0.8, -1.0, 0}, {0.8, 1.0, 0.3}, wood);
  Part({-0.78, -0.96, 0.3}, {0.78, 0.98, top}, sheet);
  Part({-0.8, -1.04, 0}, {0.8, -1.0, 1.0}, wood);
}

void LayoutBuilder::Counter(const Vector2d& p, double yaw, double top, double len) {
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

void LayoutBuilder::CoffeeTable(const Vector2d& p, double yaw, double top) {
  Begin(FurnitureClass::kCoffeeTable, p, yaw, top);
  const int wood = RandomWood();
  Part({-0.5, -0.28, top - 0.04}, {0.5, 0.28, top}, wood);
  Part({-0.46, -0.24, 0}, {0.46, 0.24, 0.08}, wood);
  for (int sx : {-1, 1}) Part({sx * 0.44 - 0.03, -0.24, 0.08}, {sx * 0.44 + 0.03, 0.24, top - 0.04}, wood);
  if (cfg_.distractors) Clutter(p, yaw, top, 1.0, 0.56);
}

void LayoutBuilder::Shelf(const Vector2d& p, double yaw, double w, double d, double height) {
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

void LayoutBuilder::Cabinet(const Vector2d& p, double yaw, double w, double d, double top,
             FurnitureClass cls) {
  Begin(cls, p, yaw, top);
  Part({-w / 2, -d / 2, 0}, {w / 2, d / 2, top}, RandomWood());
  if (cfg_.distractors) Clutter(p, yaw, top, w, d);
}

}  // namespace metricsfm::synth
