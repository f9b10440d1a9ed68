#include "support/dense_score.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>

#include "support/similarity_fit.hpp"

namespace fs = std::filesystem;

namespace metricsfm::test {
namespace {

// Points hashed into cubic cells, for neighbours within one cell size.
class Grid {
 public:
  Grid(const std::vector<Eigen::Vector3f>& pts, float cell) : pts_(pts), cell_(cell) {
    for (std::size_t i = 0; i < pts.size(); ++i) cells_[Key(pts[i])].push_back(static_cast<std::uint32_t>(i));
  }
  template <typename F>
  void Near(const Eigen::Vector3f& p, F&& f) const {
    const long long x = Coord(p.x()), y = Coord(p.y()), z = Coord(p.z());
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(Pack(x + dx, y + dy, z + dz));
          if (it == cells_.end()) continue;
          for (std::uint32_t i : it->second) f(i, pts_[i]);
        }
  }

 private:
  long long Coord(float v) const { return static_cast<long long>(std::floor(v / cell_)); }
  static std::uint64_t Pack(long long x, long long y, long long z) {
    return (std::uint64_t(x & 0x1FFFFF) << 42) | (std::uint64_t(y & 0x1FFFFF) << 21) | std::uint64_t(z & 0x1FFFFF);
  }
  std::uint64_t Key(const Eigen::Vector3f& p) const { return Pack(Coord(p.x()), Coord(p.y()), Coord(p.z())); }
  const std::vector<Eigen::Vector3f>& pts_;
  float cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace

std::string DenseScore::Text() const {
  std::ostringstream s;
  s.precision(4);
  s << "fused=" << fused << " within_2cm=" << 100 * within_2cm << "% within_5cm=" << 100 * within_5cm
    << "% completeness_5cm=" << 100 * completeness_5cm << "% (of " << scan_visible
     << " visible scan points; floor " << 100 * completeness_floor << "% walls " << 100 * completeness_walls
    << "% ceiling " << 100 * completeness_ceiling << "% furniture " << 100 * completeness_furniture
    << "%; walls are " << 100 * visible_walls_share << "% of the visible surface) within_2cm by surface (floor " << 100 * within_2cm_floor << "% walls " << 100 * within_2cm_walls
    << "% furniture " << 100 * within_2cm_furniture << "%, walls hold " << 100 * walls_share
    << "% of the points) median_error=" << 100 * median_error_m << "cm fit_rms=" << 100 * fit_rms_m
    << "cm offsets_cm floor=" << 100 * floor_offset_m << " walls=" << 100 * wall_offset_m[0] << ","
    << 100 * wall_offset_m[1] << "," << 100 * wall_offset_m[2] << "," << 100 * wall_offset_m[3];
  return s.str();
}

std::map<std::string, Eigen::Vector3d> TruthCenters(const fs::path& truth_json) {
  std::ifstream f(truth_json);
  const auto j = nlohmann::json::parse(f);
  std::map<std::string, Eigen::Vector3d> out;
  for (const auto& im : j.at("images")) {
    const auto& t = im.at("camera_to_world").at("translation");
    out[im.at("name").get<std::string>()] = {t[0].get<double>(), t[1].get<double>(), t[2].get<double>()};
  }
  return out;
}

DenseScore ScoreDense(const PointCloud& fused, const Reconstruction& model, const fs::path& truth_json,
                      const PointCloud& scan, const SynthScene& scene, int min_views) {
  DenseScore score;
  std::map<std::string, Eigen::Vector3d> centers;
  for (const auto& [id, im] : model.images) centers[im.name] = im.ProjectionCenter();
  const auto truth = TruthCenters(truth_json);
  const SimilarityFit fit = FitSimilarity(centers, truth);
  score.fit_rms_m = fit.rms;
  score.fit_scale = fit.scale;
  score.fused = fused.size();
  if (fused.empty() || scan.empty()) return score;

  std::vector<Eigen::Vector3f> pts(fused.size());
  const Eigen::Matrix3f sR = (fit.scale * fit.R).cast<float>();
  const Eigen::Vector3f t = fit.t.cast<float>();
  for (std::size_t i = 0; i < fused.size(); ++i) pts[i] = sR * fused.positions[i] + t;

  // Accuracy: distance to the surface the scan samples. A scan point stands for a disc of its
  // spacing's radius, so within it the distance is the one to its tangent plane.
  const float kCell = 0.05f;
  const Grid scan_grid(scan.positions, kCell);
  float spacing = 0.02f;
  std::vector<double> errors(pts.size());
  std::size_t in2 = 0, in5 = 0;
  // The kind of surface a scan point lies on: floor, wall, ceiling (by normal) or furniture.
  const ScalarField* object = scan.FindField("object");
  auto kind_of = [&](std::size_t k) {
    if (object && object->values[k] >= 0) return 3;
    const float nz = scan.has_normals() ? scan.normals[k].z() : 0.0f;
    return nz > 0.9f ? 0 : nz < -0.9f ? 2 : 1;
  };
  std::size_t kind_fused[4] = {0, 0, 0, 0}, kind_in2[4] = {0, 0, 0, 0};
  std::vector<double> offsets[5];  // signed, on the floor and on the walls facing +x, -x, +y, -y
  for (std::size_t i = 0; i < pts.size(); ++i) {
    float best = 1e9f;
    std::int64_t nearest = -1;
    scan_grid.Near(pts[i], [&](std::uint32_t k, const Eigen::Vector3f& q) {
      const Eigen::Vector3f d = pts[i] - q;
      float dist = d.norm();
      if (scan.has_normals()) {
        const Eigen::Vector3f& n = scan.normals[k];
        const float normal_part = std::abs(n.dot(d));
        const float lateral = std::sqrt(std::max(0.0f, d.squaredNorm() - normal_part * normal_part));
        if (lateral <= spacing) dist = normal_part;
      }
      if (dist < best) best = dist, nearest = k;
    });
    errors[i] = best;
    in2 += best <= 0.02f;
    in5 += best <= 0.05f;
    if (nearest >= 0) {
      const int kind = kind_of(std::size_t(nearest));
      ++kind_fused[kind];
      kind_in2[kind] += best <= 0.02f;
      if (kind <= 1 && scan.has_normals()) {  // floor or wall: the signed offset, by wall orientation
        const Eigen::Vector3f& n = scan.normals[std::size_t(nearest)];
        const int side = kind == 0 ? 4
                         : std::abs(n.x()) > std::abs(n.y()) ? (n.x() > 0 ? 0 : 1)
                                                             : (n.y() > 0 ? 2 : 3);
        offsets[side].push_back(n.dot(pts[i] - scan.positions[std::size_t(nearest)]));
      }
    }
  }
  auto median = [](std::vector<double>& v) {
    if (v.empty()) return std::nan("");
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  for (int w = 0; w < 4; ++w) score.wall_offset_m[w] = median(offsets[w]);
  score.floor_offset_m = median(offsets[4]);
  double* acc[4] = {&score.within_2cm_floor, &score.within_2cm_walls, &score.within_2cm_ceiling,
                    &score.within_2cm_furniture};
  for (int i = 0; i < 4; ++i)
    if (kind_fused[i]) *acc[i] = double(kind_in2[i]) / double(kind_fused[i]);
  score.walls_share = double(kind_fused[1]) / double(pts.size());
  score.within_2cm = double(in2) / double(pts.size());
  score.within_5cm = double(in5) / double(pts.size());
  std::nth_element(errors.begin(), errors.begin() + long(errors.size() / 2), errors.end());
  score.median_error_m = errors[errors.size() / 2];

  // Completeness over the scan points some truth camera sees.
  const SceneRays rays(scene);
  const Camera& cam = scene.camera;
  const Grid fused_grid(pts, kCell);
  std::size_t visible = 0, covered = 0;
  std::size_t kind_visible[4] = {0, 0, 0, 0}, kind_covered[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < scan.size(); ++k) {
    const Eigen::Vector3d p = scan.positions[k].cast<double>();
    int views = 0;
    for (const auto& pose : scene.poses) {
      const Eigen::Vector3d dir = p - pose.center;
      if (scan.has_normals() && scan.normals[k].cast<double>().dot(dir) > 0) continue;  // back face
      const Eigen::Vector3d pc = pose.R_cam_to_world.transpose() * dir;
      const auto px = cam.Project(pc);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() >= double(cam.width) || px->y() >= double(cam.height)) continue;
      SceneRayHit hit;
      if (!rays.Cast(pose.center, dir, hit)) continue;
      if (std::abs(hit.t - 1.0) * dir.norm() < 0.02 && ++views >= min_views) break;
    }
    if (views < min_views) continue;
    ++visible;
    const int kind = kind_of(k);
    ++kind_visible[kind];
    bool near = false;
    const Eigen::Vector3f q = scan.positions[k];
    fused_grid.Near(q, [&](std::uint32_t, const Eigen::Vector3f& f) { near = near || (f - q).squaredNorm() <= 0.0025f; });
    covered += near;
    kind_covered[kind] += near;
  }
  double* kinds[4] = {&score.completeness_floor, &score.completeness_walls, &score.completeness_ceiling,
                      &score.completeness_furniture};
  for (int i = 0; i < 4; ++i)
    if (kind_visible[i]) *kinds[i] = double(kind_covered[i]) / double(kind_visible[i]);
  score.scan_visible = visible;
  if (visible) score.visible_walls_share = double(kind_visible[1]) / double(visible);
  score.completeness_5cm = visible ? double(covered) / double(visible) : 0;
  return score;
}

}  // namespace metricsfm::test
