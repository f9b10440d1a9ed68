// Deterministic randomness for the generator. std::uniform_*_distribution differ between
// standard libraries, so the draws are spelled out here: the same seed gives the same scene on
// every platform. Hash-based noise gives each pixel its own value without shared state, so
// multi-threaded rendering stays byte-identical.
#pragma once

#include <cmath>
#include <cstdint>

namespace metricsfm::synth {

inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(SplitMix64(seed ^ 0x6d65747269637366ull)) {}
  std::uint64_t Next() { return state_ = SplitMix64(state_); }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int UniformInt(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(Next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool Chance(double p) { return Uniform() < p; }
  double Normal(double mean, double sd) {
    // Box-Muller; one value per call keeps the sequence simple to reason about.
    const double u1 = 1.0 - Uniform(), u2 = Uniform();
    return mean + sd * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  // A child stream: independent of how many draws the parent makes later.
  Rng Fork(std::uint64_t tag) { return Rng(Next() ^ SplitMix64(tag)); }

 private:
  std::uint64_t state_;
};

// Hash of lattice coordinates to [0, 1).
inline double Hash3(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t seed) {
  std::uint64_t h = SplitMix64(seed ^ static_cast<std::uint64_t>(x) * 0x8da6b343ull);
  h = SplitMix64(h ^ static_cast<std::uint64_t>(y) * 0xd8163841ull);
  h = SplitMix64(h ^ static_cast<std::uint64_t>(z) * 0xcb1ab31full);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

// Smooth value noise in 2D, values in [0, 1).
inline double ValueNoise(double x, double y, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = Hash3(ix, iy, 0, seed), b = Hash3(ix + 1, iy, 0, seed);
  const double c = Hash3(ix, iy + 1, 0, seed), d = Hash3(ix + 1, iy + 1, 0, seed);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

// Fractal sum of `octaves` value-noise layers, in [0, 1).
inline double Fbm(double x, double y, int octaves, std::uint64_t seed) {
  double sum = 0, amp = 0.5, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * ValueNoise(x, y, seed + static_cast<std::uint64_t>(o) * 131);
    norm += amp;
    x *= 2.03;
    y *= 2.03;
    amp *= 0.5;
  }
  return sum / norm;
}

}  // namespace metricsfm::synth
