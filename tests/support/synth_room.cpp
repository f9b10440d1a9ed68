#include "support/synth_room.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "support/truth_model.hpp"

namespace metricsfm::test {

PointCloud Transform(const PointCloud& cloud, const Similarity& sim) {
  PointCloud out = cloud;
  for (auto& p : out.positions) p = sim.Apply(p.cast<double>()).cast<float>();
  for (auto& n : out.normals) n = (sim.R * n.cast<double>()).cast<float>();
  return out;
}

Reconstruction Transform(const Reconstruction& model, const Similarity& sim) {
  Reconstruction out = model;
  for (auto& [id, im] : out.images) {
    const Eigen::Vector3d c = sim.Apply(im.ProjectionCenter());
    const Eigen::Matrix3d R = im.RotationWorldToCamera() * sim.R.transpose();
    im.qvec = RotationToQuaternion(R);
    im.tvec = -R * c;
  }
  for (auto& [id, p] : out.points3D) p.xyz = sim.Apply(p.xyz);
  return out;
}

SynthRoomInput MakeSynthRoom(std::uint64_t seed, double spacing, const Similarity& sim, double roll_jitter_deg) {
  SynthConfig cfg = SynthPreset("default");
  cfg.seed = seed;
  cfg.roll_jitter_deg = roll_jitter_deg;
  cfg.num_images = 30;
  SynthRoomInput r;
  r.scene = GenerateScene(cfg);
  r.to_input = sim;
  r.cloud = Transform(SampleScan(r.scene, spacing), sim);
  r.cloud.normals.clear();  // a reconstruction's cloud comes without trustworthy normals
  r.cloud.fields.clear();
  double h = 0;
  for (const auto& pose : r.scene.poses) h += pose.center.z();
  r.mean_camera_height = h / static_cast<double>(r.scene.poses.size());
  r.cameras = Transform(TruthModel(r.scene), sim);
  r.true_up = sim.R * Eigen::Vector3d::UnitZ();
  return r;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

double FloorError(const SynthRoomInput& room, const Alignment& al) {
  const Eigen::Vector3d centre = room.to_input.Apply(Eigen::Vector3d(room.scene.width / 2, room.scene.depth / 2, 0));
  const double height = al.Apply(centre).z();  // 0 when the floor is exact
  return std::abs(height) / (room.to_input.scale * room.mean_camera_height);
}

PointCloud KeepCeilingInside(const PointCloud& scan, const SynthScene& scene, const Eigen::Vector2d& keep_min,
                             const Eigen::Vector2d& keep_max) {
  PointCloud out;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d p = scan.positions[i].cast<double>();
    const bool inside = (p.head<2>().array() >= keep_min.array()).all() && (p.head<2>().array() <= keep_max.array()).all();
    if (p.z() > scene.ceiling - 0.02 && !inside) continue;
    out.positions.push_back(scan.positions[i]);
    if (scan.has_colors()) out.colors.push_back(scan.colors[i]);
    if (scan.has_normals()) out.normals.push_back(scan.normals[i]);
  }
  return out;
}

}  // namespace metricsfm::test
