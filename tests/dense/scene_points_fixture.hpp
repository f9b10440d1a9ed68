// Shared by the dense stage's scene-point tests (Manhattan walls, inner walls): a 5 x 4 x 2.5 m
// room's size, reproducible uniform numbers and the floor plane z = 0.
#pragma once

#include <cstdint>

#include "scene_planes_internal.hpp"

namespace metricsfm::dense::test {

constexpr float kRoomX = 5.0f, kRoomY = 4.0f, kHeight = 2.5f;

// Reproducible uniform numbers in [0, 1) (SplitMix64 over a counter).
struct Uniform {
  std::uint64_t n = 0;
  float operator()() {
    std::uint64_t z = (n += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return float((z ^ (z >> 31)) >> 40) / float(1ull << 24);
  }
};

inline ScenePlane Floor() {
  ScenePlane f;
  f.n = Eigen::Vector3f::UnitZ();
  f.d = 0;
  return f;
}

}  // namespace metricsfm::dense::test
