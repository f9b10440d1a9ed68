#include "textures.hpp"

#include <algorithm>
#include <cmath>

#include "random.hpp"

namespace metricsfm::synth {
namespace {

Eigen::Vector3d Mix(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double t) { return a + (b - a) * t; }

// Planks along u: rows of width `scale`, random lengths, per-plank tone and a stretched grain.
Eigen::Vector3d Wood(const Material& m, double u, double v) {
  const double row = std::floor(v / m.scale);
  const auto irow = static_cast<std::int64_t>(row);
  const double plank_len = m.scale * 8;
  const double offset = Hash3(irow, 0, 1, m.seed) * plank_len;
  const double col = std::floor((u + offset) / plank_len);
  const auto icol = static_cast<std::int64_t>(col);
  const double tone = Hash3(irow, icol, 2, m.seed);
  const double grain = Fbm(u * 3.0, v * 60.0, 4, m.seed + static_cast<std::uint64_t>(irow * 7 + icol));
  const double rings = 0.5 + 0.5 * std::sin((v * 90.0 + grain * 12.0));
  Eigen::Vector3d c = Mix(m.color, m.color2, 0.25 + 0.5 * tone);
  c *= 0.78 + 0.22 * rings * grain + 0.1 * grain;
  // Dark seams between planks.
  const double fv = v / m.scale - row, fu = (u + offset) / plank_len - col;
  if (fv < 0.04 || fu < 0.006) c *= 0.45;
  return c;
}

// Tiles: each tile its own tone and marbling, so the grid is not one repeated pattern.
Eigen::Vector3d Tiles(const Material& m, double u, double v) {
  const double tu = std::floor(u / m.scale), tv = std::floor(v / m.scale);
  const double fu = u / m.scale - tu, fv = v / m.scale - tv;
  const double grout = 0.025;
  if (fu < grout || fv < grout) return m.color2 * 0.55;
  const auto iu = static_cast<std::int64_t>(tu), iv = static_cast<std::int64_t>(tv);
  const double tone = Hash3(iu, iv, 3, m.seed);
  const double speckle = Fbm(u * 40, v * 40, 3, m.seed);
  const double veins = Fbm(u * 5 + 37 * tone, v * 5 - 11 * tone, 5, m.seed + 9);
  const double vein = std::abs(veins - 0.5) < 0.03 ? 0.75 : 1.0;  // thin dark veins
  return m.color * (0.78 + 0.2 * tone + 0.12 * speckle) * vein;
}

// Carpet: a woven fleck (visible from a few metres, unlike single fibres) over broad mottling.
Eigen::Vector3d Carpet(const Material& m, double u, double v) {
  const double fleck = Fbm(u * 60, v * 60, 2, m.seed + 3);
  const double fine = Hash3(static_cast<std::int64_t>(std::floor(u * 300)), static_cast<std::int64_t>(std::floor(v * 300)), 4, m.seed);
  const double mottle = Fbm(u * 4, v * 4, 5, m.seed);
  return Mix(m.color, m.color2, mottle) * (0.7 + 0.45 * fleck + 0.1 * fine);
}

// Painted plaster: almost uniform, a faint low-contrast texture.
Eigen::Vector3d Plaster(const Material& m, double u, double v) {
  const double n = Fbm(u * 2.5, v * 2.5, 6, m.seed);
  return m.color * (0.92 + 0.12 * n);
}

// Upholstery: a coarse weave, blotches a few centimetres across, darker seams every 40 cm.
Eigen::Vector3d Fabric(const Material& m, double u, double v) {
  const double weave = Fbm(u * 80, v * 80, 2, m.seed + 1);
  const double blotch = Fbm(u * 15, v * 15, 3, m.seed);
  const double fu = u / 0.4 - std::floor(u / 0.4), fv = v / 0.4 - std::floor(v / 0.4);
  const double seam = (fu < 0.015 || fv < 0.015) ? 0.7 : 1.0;
  return Mix(m.color, m.color2, blotch) * (0.7 + 0.5 * weave) * seam;
}

// Brushed or painted metal: streaks along u, scuffs.
Eigen::Vector3d Metal(const Material& m, double u, double v) {
  const double streak = Fbm(u * 8, v * 120, 3, m.seed);
  const double scuff = Fbm(u * 25, v * 25, 3, m.seed + 5);
  return m.color * (0.7 + 0.35 * streak + 0.2 * (scuff > 0.62 ? 1.0 : 0.0));
}

// Book spines, labels, boxes: bands of saturated colours with "print".
Eigen::Vector3d Paper(const Material& m, double u, double v) {
  const double band = std::floor(u / (m.scale * 0.5));
  const double h = Hash3(static_cast<std::int64_t>(band), 0, 5, m.seed);
  Eigen::Vector3d c(0.2 + 0.7 * Hash3(static_cast<std::int64_t>(band), 1, 6, m.seed), 0.2 + 0.7 * h,
                    0.2 + 0.7 * Hash3(static_cast<std::int64_t>(band), 2, 7, m.seed));
  const double print = Hash3(static_cast<std::int64_t>(std::floor(u * 120)), static_cast<std::int64_t>(std::floor(v * 60)), 8, m.seed);
  if (print > 0.8) c *= 0.4;
  return c;
}

// Posters and pictures: a frame around random rectangles and discs of colour.
Eigen::Vector3d Poster(const Material& m, double u, double v) {
  Eigen::Vector3d c = m.color2;
  for (int k = 0; k < 14; ++k) {
    const double cx = Hash3(k, 0, 9, m.seed) * m.scale, cy = Hash3(k, 1, 9, m.seed) * m.scale;
    const double r = (0.05 + 0.2 * Hash3(k, 2, 9, m.seed)) * m.scale;
    const bool disc = Hash3(k, 3, 9, m.seed) < 0.5;
    const double du = u - cx, dv = v - cy;
    const bool inside = disc ? du * du + dv * dv < r * r : std::abs(du) < r && std::abs(dv) < r * 0.6;
    if (inside)
      c = Eigen::Vector3d(Hash3(k, 4, 9, m.seed), Hash3(k, 5, 9, m.seed), Hash3(k, 6, 9, m.seed)) * 0.9 + Eigen::Vector3d::Constant(0.05);
  }
  const double grain = Fbm(u * 50, v * 50, 2, m.seed);
  return c * (0.9 + 0.1 * grain);
}

}  // namespace

Eigen::Vector3d Albedo(const Material& m, double u, double v) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  switch (m.kind) {
    case MaterialKind::kWood: c = Wood(m, u, v); break;
    case MaterialKind::kTiles: c = Tiles(m, u, v); break;
    case MaterialKind::kCarpet: c = Carpet(m, u, v); break;
    case MaterialKind::kPlaster: c = Plaster(m, u, v); break;
    case MaterialKind::kFabric: c = Fabric(m, u, v); break;
    case MaterialKind::kMetal: c = Metal(m, u, v); break;
    case MaterialKind::kPaper: c = Paper(m, u, v); break;
    case MaterialKind::kPoster: c = Poster(m, u, v); break;
    case MaterialKind::kGlass: c = m.color; break;
  }
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

}  // namespace metricsfm::synth
