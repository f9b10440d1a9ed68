// Without cameras, which way is up: furniture stands on the floor. Off the box's six faces the
// cloud is objects - chairs, tables, beds, cabinets - and every one of them reaches down to the
// floor (legs, panels, a base) while none reaches the ceiling; along a wall's normal only the
// pieces against that wall reach it, those against the opposite wall reach the other end, and
// those in the middle reach neither.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

#include "align_steps.hpp"

namespace metricsfm::align {
namespace {

// Union-find over voxel indices.
struct Components {
  std::vector<std::size_t> root;
  explicit Components(std::size_t n) : root(n) { std::iota(root.begin(), root.end(), std::size_t{0}); }
  std::size_t Find(std::size_t i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  }
  void Join(std::size_t a, std::size_t b) { root[Find(a)] = Find(b); }
};

std::uint64_t CellKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  const std::uint64_t m = (1u << 21) - 1;
  return (static_cast<std::uint64_t>(x) & m) | ((static_cast<std::uint64_t>(y) & m) << 21) |
         ((static_cast<std::uint64_t>(z) & m) << 42);
}

}  // namespace

std::vector<double> OneEndContact(const geometry::PlaneAnalysis& a, const std::vector<Eigen::Vector3d>& axes) {
  const std::size_t n = a.voxels.size(), k = axes.size();
  std::vector<double> out(k, 0.0);
  if (n < 100 || !(a.voxel > 0)) return out;
  // Each axis's extent (1 % to 99 % of the voxels): its ends are the box's faces.
  std::vector<double> lo(k), hi(k);
  std::vector<std::vector<double>> h(k, std::vector<double>(n));
  for (std::size_t j = 0; j < k; ++j) {
    for (std::size_t i = 0; i < n; ++i) h[j][i] = axes[j].dot(a.voxels[i].cast<double>());
    const AxisSpan span = VoxelSpan(h[j]);
    lo[j] = span.lo;
    hi[j] = span.hi;
  }
  const double face = 2.5 * a.voxel, reach = 4.0 * a.voxel;
  // Object voxels: off every face; joined with their 26 neighbours.
  std::vector<bool> object(n, false);
  std::unordered_map<std::uint64_t, std::size_t> cells;
  std::vector<std::int64_t> cx(n), cy(n), cz(n);
  for (std::size_t i = 0; i < n; ++i) {
    bool on_face = false;
    for (std::size_t j = 0; j < k && !on_face; ++j) on_face = h[j][i] < lo[j] + face || h[j][i] > hi[j] - face;
    if (on_face) continue;
    cx[i] = static_cast<std::int64_t>(std::floor(a.voxels[i].x() / a.voxel));
    cy[i] = static_cast<std::int64_t>(std::floor(a.voxels[i].y() / a.voxel));
    cz[i] = static_cast<std::int64_t>(std::floor(a.voxels[i].z() / a.voxel));
    object[i] = true;
    cells.emplace(CellKey(cx[i], cy[i], cz[i]), i);
  }
  Components comp(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!object[i]) continue;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find(CellKey(cx[i] + dx, cy[i] + dy, cz[i] + dz));
          if (it != cells.end()) comp.Join(i, it->second);
        }
  }
  // Per object and axis: its lowest and highest extent.
  struct Extent {
    double count = 0;
    std::vector<double> min, max;
  };
  std::unordered_map<std::size_t, Extent> objects;
  for (std::size_t i = 0; i < n; ++i) {
    if (!object[i]) continue;
    Extent& e = objects[comp.Find(i)];
    if (e.min.empty()) e.min.assign(k, 1e300), e.max.assign(k, -1e300);
    e.count += 1;
    for (std::size_t j = 0; j < k; ++j) {
      e.min[j] = std::min(e.min[j], h[j][i]);
      e.max[j] = std::max(e.max[j], h[j][i]);
    }
  }
  for (std::size_t j = 0; j < k; ++j) {
    double total = 0, low = 0, high = 0;
    for (const auto& [id, e] : objects) {
      if (e.count < 10) continue;  // specks
      total += e.count;
      const bool at_low = e.min[j] < lo[j] + reach, at_high = e.max[j] > hi[j] - reach;
      if (at_low != at_high) (at_low ? low : high) += e.count;
    }
    out[j] = total > 0 ? std::abs(low - high) / total : 0.0;
  }
  return out;
}

}  // namespace metricsfm::align
