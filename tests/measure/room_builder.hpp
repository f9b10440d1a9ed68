// Labelled clouds of known rooms for the measurement tests: segments of points on a 5 cm grid
// with 1 cm noise, in room coordinates turned and moved into the model's frame.
#pragma once

#include <cmath>
#include <random>

#include "metricsfm/measure.hpp"

namespace metricsfm::test {

struct RoomBuilder {
  double yaw = 0;  // radians about z
  Eigen::Vector2d origin{0.7, -1.3};
  std::mt19937 rng{11};
  RoomInputs in;

  int AddSegment(SegmentClass kind, bool floor = false, bool ceiling = false) {
    PlaneSegment s;
    s.id = static_cast<int>(in.segments.size());
    s.kind = kind;
    s.is_floor = floor;
    s.is_ceiling = ceiling;
    in.segments.push_back(s);
    return s.id;
  }
  // Room coordinates (u along the first wall, v across, z up) to the model's frame, 1 cm noise.
  void Add(int label, double u, double v, double z) {
    std::normal_distribution<double> noise(0, 0.01);
    const Eigen::Vector2d p = origin + Eigen::Vector2d(std::cos(yaw) * u - std::sin(yaw) * v, std::sin(yaw) * u + std::cos(yaw) * v);
    in.points.emplace_back(static_cast<float>(p.x() + noise(rng)), static_cast<float>(p.y() + noise(rng)),
                           static_cast<float>(z + noise(rng)));
    in.labels.push_back(label);
  }
  void Horizontal(int label, double u0, double u1, double v0, double v1, double z) {
    for (double u = u0; u <= u1; u += 0.05)
      for (double v = v0; v <= v1; v += 0.05) Add(label, u, v, z);
  }
  // The grid's points over [u0, u1] x [v0, v1] at height z for which keep(u, v) holds.
  template <typename Keep>
  void HorizontalWhere(int label, double u0, double u1, double v0, double v1, double z, Keep&& keep) {
    for (double u = u0; u <= u1; u += 0.05)
      for (double v = v0; v <= v1; v += 0.05)
        if (keep(u, v)) Add(label, u, v, z);
  }
  // A vertical rectangle from (u0, v0) to (u1, v1) on the floor, z0 to z1.
  void Vertical(int label, double u0, double v0, double u1, double v1, double z0, double z1) {
    const double len = std::hypot(u1 - u0, v1 - v0);
    for (double t = 0; t <= len; t += 0.05)
      for (double z = z0; z <= z1; z += 0.05) Add(label, u0 + (u1 - u0) * t / len, v0 + (v1 - v0) * t / len, z);
  }
};

}  // namespace metricsfm::test
