// Which registered images the dense stage uses when the model has more than it needs: a long
// video's keyframes overlap so much that depth maps of all of them repeat the same surface, and
// the stereo's time grows with every image. Farthest-point sampling over the cameras' poses keeps
// the ones that see the scene from places and directions the kept ones do not.
#include <algorithm>
#include <cmath>
#include <limits>

#include "metricsfm/dense.hpp"
#include "metricsfm/io/reconstruction.hpp"

namespace metricsfm {
namespace {

struct Pose {
  std::uint32_t id;
  Eigen::Vector3d centre, axis;  // the optical axis, a unit vector in the world
};

// The median distance from a camera to the points it sees: what a turn of the view is worth in
// metres of the scene it sweeps, whatever the model's scale.
double MedianViewingDistance(const Reconstruction& model) {
  std::vector<double> d;
  for (const auto& [id, p] : model.points3D) {
    if (p.track.empty()) continue;
    const auto& image = model.images.at(p.track.front().image_id);
    d.push_back((p.xyz - image.ProjectionCenter()).norm());
  }
  if (d.empty()) return 1.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return std::max(d[d.size() / 2], 1e-9);
}

}  // namespace

std::vector<std::uint32_t> SelectDenseViews(const Reconstruction& model, std::size_t max_images) {
  std::vector<Pose> poses;
  for (const auto& [id, image] : model.images)
    poses.push_back({id, image.ProjectionCenter(), image.RotationWorldToCamera().row(2).transpose()});
  std::vector<std::uint32_t> kept;
  if (max_images == 0 || poses.size() <= max_images) {
    for (const Pose& p : poses) kept.push_back(p.id);
    return kept;
  }
  const double depth = MedianViewingDistance(model);
  // Two views differ by the distance between their centres plus the arc their axes sweep at the
  // viewing distance: a camera that only turned still sees new surface.
  auto distance = [&](const Pose& a, const Pose& b) {
    return (a.centre - b.centre).norm() + depth * std::acos(std::clamp(a.axis.dot(b.axis), -1.0, 1.0));
  };
  std::vector<double> nearest(poses.size(), std::numeric_limits<double>::infinity());
  std::size_t next = 0;  // the first image by id (for a video, the first keyframe) starts the set
  for (std::size_t k = 0; k < max_images; ++k) {
    kept.push_back(poses[next].id);
    std::size_t farthest = 0;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      nearest[i] = std::min(nearest[i], distance(poses[i], poses[next]));
      if (nearest[i] > nearest[farthest]) farthest = i;
    }
    next = farthest;
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

Reconstruction SubsetModel(const Reconstruction& model, const std::vector<std::uint32_t>& image_ids) {
  Reconstruction out;
  for (std::uint32_t id : image_ids) {
    Image image = model.images.at(id);
    for (Point2D& p : image.points2D) p.point3D_id = kInvalidPoint3DId;
    out.cameras.emplace(image.camera_id, model.cameras.at(image.camera_id));
    out.images.emplace(id, std::move(image));
  }
  // A point stays where two kept images see it: the stereo's depth ranges and source views come
  // from the points the views share.
  for (const auto& [pid, point] : model.points3D) {
    Point3D p = point;
    p.track.clear();
    for (const TrackElement& t : point.track)
      if (out.images.count(t.image_id)) p.track.push_back(t);
    if (p.track.size() < 2) continue;
    for (const TrackElement& t : p.track) out.images.at(t.image_id).points2D.at(t.point2D_idx).point3D_id = pid;
    out.points3D.emplace(pid, std::move(p));
  }
  return out;
}

}  // namespace metricsfm
