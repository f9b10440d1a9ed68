#include "support/scene_segments.hpp"

#include <cmath>
#include <map>
#include <numbers>

namespace metricsfm::test {

std::string PriorClassOf(FurnitureClass c) {
  switch (c) {
    case FurnitureClass::kDesk:
    case FurnitureClass::kTable: return "table_top";
    case FurnitureClass::kChair:
    case FurnitureClass::kOfficeChair:
    case FurnitureClass::kStool: return "chair_seat";
    case FurnitureClass::kSofa: return "sofa_seat";
    case FurnitureClass::kBed: return "bed_top";
    case FurnitureClass::kCounter: return "kitchen_counter";
    default: return "";
  }
}

FurnitureHeights HeightsFromPriors(const PriorTable& priors, bool exact) {
  FurnitureHeights h;
  auto from = [&](const char* name) {
    const FurniturePrior* p = priors.Find(name);
    HeightPrior out{p->mean, exact ? 0.0 : p->sd, p->lo, p->hi};
    return out;
  };
  h.desk = h.table = from("table_top");
  h.chair = h.office_chair = h.stool = from("chair_seat");
  h.sofa = from("sofa_seat");
  h.bed = from("bed_top");
  h.counter = from("kitchen_counter");
  if (exact) h.CollapseToMeans();
  return h;
}

TruthSegments SegmentsFromScene(const SynthScene& scene, double units_per_metre, double noise_m, std::mt19937& rng) {
  TruthSegments out;
  std::normal_distribution<double> noise(0.0, 1.0);
  int id = 0;
  for (const auto& o : scene.objects) {
    for (int b : o.boxes) {
      const Box& box = scene.boxes[b];
      if (box.half.x() < 0.1 || box.half.y() < 0.1) continue;
      const double top = box.center.z() + box.half.z();
      if (top < 0.05 || top > 0.97 * scene.ceiling) continue;
      // Hidden: another box stands on this top over its centre (a sofa base under its cushion).
      bool covered = false;
      for (const Box& other : scene.boxes) {
        if (&other == &box || std::abs(other.center.z() - other.half.z() - top) > 0.005) continue;
        const Eigen::Vector2d d = (box.center - other.center).head<2>();
        const double c = std::cos(other.yaw), sn = std::sin(other.yaw);
        if (std::abs(c * d.x() + sn * d.y()) < other.half.x() && std::abs(-sn * d.x() + c * d.y()) < other.half.y())
          covered = true;
      }
      if (covered) continue;
      PlaneSegment s;
      s.id = id++;
      s.kind = SegmentClass::kHorizontal;
      const double h = (top + noise_m * noise(rng)) * units_per_metre;
      s.height = h;
      s.centroid = Eigen::Vector3d(box.center.x(), box.center.y(), top) * units_per_metre;
      s.centroid.z() = h;
      s.height_spread = 0.003 * units_per_metre;
      const double area = (box.cylinder ? std::numbers::pi : 4.0) * box.half.x() * box.half.y();
      s.area = area * units_per_metre * units_per_metre;
      s.extent = Eigen::Vector3d(2 * std::max(box.half.x(), box.half.y()), 2 * std::min(box.half.x(), box.half.y()), 0) *
                 units_per_metre;
      s.num_points = static_cast<std::size_t>(area / (0.02 * 0.02));
      out.segments.push_back(s);
      const bool defining = std::abs(top - o.top_height) < 1e-6;
      out.truth.push_back(defining ? PriorClassOf(o.cls) : "");
    }
  }
  return out;
}

double OracleScale(const SynthScene& scene, const PriorTable& priors, double units_per_metre, double rho) {
  std::map<std::string, ClassGroup> groups;
  for (const auto& o : scene.objects) {
    const std::string cls = PriorClassOf(o.cls);
    const FurniturePrior* p = cls.empty() ? nullptr : priors.Find(cls);
    if (!p || !p->enabled) continue;
    ClassGroup& g = groups[cls];
    g.prior_mean = p->mean;
    g.prior_sd = p->sd;
    g.heights.push_back(o.top_height * units_per_metre);
  }
  std::vector<ClassGroup> list;
  for (auto& [k, g] : groups) list.push_back(g);
  return CombineClassGroups(list, rho).scale;
}

}  // namespace metricsfm::test
