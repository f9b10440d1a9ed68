// The floor: the lowest large horizontal plane below every camera, or, where much of the cloud
// lies below that support, the lowest level of a finer plane analysis of the points below it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "align_steps.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io/reconstruction.hpp"

namespace metricsfm::align {
namespace {

// A floor the alignment's coarse voxels missed. A plain floor seen in parts under desks
// reconstructs sparsely, and in a denser cloud (finer depth maps) its few points fall into too
// few of the coarse voxels to form regions, so the lowest large support is a desk top with much
// of the cloud below it. Looks again among the points below that support at the segmentation's
// finer voxels (relative to those points' own spacing) for the lowest horizontal plane below
// every camera. Returns its height (the median over the regions level with it).
struct FinerFloor {
  bool found = false;
  double offset = 0;
};

FinerFloor FloorBelowSupport(const PointCloud& cloud, const Eigen::Vector3d& u, double support_h, double tol,
                             double lowest_cam, const AlignOptions& opt) {
  FinerFloor out;
  std::vector<Eigen::Vector3f> below;
  for (const auto& p : cloud.positions)
    if (p.allFinite() && u.dot(p.cast<double>()) < support_h - tol) below.push_back(p);
  if (below.size() < static_cast<std::size_t>(std::max(200, opt.k_neighbors + 1))) return out;
  const geometry::PlaneAnalysisOptions ao =
      geometry::PlaneAnalysisOptionsOf(opt, opt.finer_floor_voxel_factor, opt.min_region_voxels);
  geometry::PlaneAnalysis a;
  try {
    a = geometry::AnalysePlanes(below, ao, "points below the lowest support");
  } catch (const Error&) {
    return out;  // too few distinct points below: keep the support
  }
  const double ch = std::cos(opt.horizontal_deg * kDeg);
  const double ftol = 3.0 * a.voxel;
  // A sparse floor far from the cameras is noisy and cut into small patches: planarity is looser
  // here than PlanarRegions' (thickness under a third of the spread, not a fifth), and a level
  // counts the patches within a few voxels of it together.
  std::vector<PlaneInfo> horiz;
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    const auto& reg = a.regions[r];
    if (reg.eigenvalues(0) > 0.1 * reg.eigenvalues(1) || std::abs(reg.normal.dot(u)) < ch) continue;
    if (u.dot(reg.centroid) >= lowest_cam - ftol) continue;
    horiz.push_back({reg.normal, reg.centroid, static_cast<double>(reg.voxels.size()), static_cast<int>(r)});
  }
  if (horiz.empty()) return out;
  auto level_weight = [&](double h) {
    double w = 0;
    for (const auto& p : horiz)
      if (std::abs(u.dot(p.centroid) - h) <= ftol) w += p.weight;
    return w;
  };
  double wmax = 0;
  for (const auto& p : horiz) wmax = std::max(wmax, level_weight(u.dot(p.centroid)));
  const PlaneInfo* floor = nullptr;
  for (const auto& p : horiz)
    if (level_weight(u.dot(p.centroid)) >= 0.25 * wmax && (!floor || u.dot(p.centroid) < u.dot(floor->centroid)))
      floor = &p;
  const double f0 = u.dot(floor->centroid);
  std::vector<double> fh;
  for (const auto& p : horiz) {
    if (std::abs(u.dot(p.centroid) - f0) > ftol) continue;
    for (int v : a.regions[static_cast<std::size_t>(p.region)].voxels)
      fh.push_back(u.dot(a.voxels[static_cast<std::size_t>(v)].cast<double>()));
  }
  std::nth_element(fh.begin(), fh.begin() + static_cast<long>(fh.size() / 2), fh.end());
  out.found = true;
  out.offset = fh[fh.size() / 2];
  return out;
}


// Heights along `u` of the cameras' projection centres (none without cameras).
std::vector<double> CameraHeights(const Reconstruction* cameras, const Eigen::Vector3d& u) {
  std::vector<double> cam_h;
  if (cameras)
    for (const auto& [id, im] : cameras->images) cam_h.push_back(u.dot(im.ProjectionCenter()));
  return cam_h;
}

// Share of the voxels more than `tol` below height h.
double ShareBelow(const geometry::PlaneAnalysis& a, const Eigen::Vector3d& u, double h, double tol) {
  std::size_t below = 0;
  for (const auto& v : a.voxels)
    if (u.dot(v.cast<double>()) < h - tol) ++below;
  return static_cast<double>(below) / static_cast<double>(a.voxels.size());
}

struct Support {
  double offset = 0;  // height along up
  double weight = 0;  // voxels of the planes level with it
};

// The lowest large horizontal plane below every camera (below all of them: a warning when none
// is, and then any horizontal plane). Its height is the median over the voxels of every
// horizontal plane level with it (a floor seen in parts, between furniture).
Support LowestSupport(const std::vector<PlaneInfo>& planes, const geometry::PlaneAnalysis& a, const Eigen::Vector3d& u,
                      double tol, double ch, double lowest_cam, bool have_cameras, Alignment& al) {
  std::vector<const PlaneInfo*> horiz, below_cams;
  for (const auto& p : planes)
    if (std::abs(p.normal.dot(u)) >= ch) {
      horiz.push_back(&p);
      if (u.dot(p.centroid) < lowest_cam - tol) below_cams.push_back(&p);
    }
  if (below_cams.empty()) {
    below_cams = horiz;
    if (have_cameras) al.warnings.push_back("no horizontal plane lies below every camera");
  }
  double wmax = 0;
  for (const auto* p : below_cams) wmax = std::max(wmax, p->weight);
  const PlaneInfo* floor = nullptr;
  for (const auto* p : below_cams)
    if (p->weight >= 0.1 * wmax && (!floor || u.dot(p->centroid) < u.dot(floor->centroid))) floor = p;
  std::vector<double> fh;
  const double f0 = u.dot(floor->centroid);
  Support s;
  for (const auto* p : below_cams) {
    if (std::abs(u.dot(p->centroid) - f0) > tol) continue;
    s.weight += p->weight;
    for (int v : a.regions[static_cast<std::size_t>(p->region)].voxels)
      fh.push_back(u.dot(a.voxels[static_cast<std::size_t>(v)].cast<double>()));
  }
  std::nth_element(fh.begin(), fh.begin() + static_cast<long>(fh.size() / 2), fh.end());
  s.offset = fh[fh.size() / 2];
  return s;
}

// Replaces the support of `al` by the finer analysis's floor below it when that leaves less of
// the cloud below; `below_frac` follows. Returns whether it did.
bool UseFinerFloor(const PointCloud& cloud, const geometry::PlaneAnalysis& a, const Eigen::Vector3d& u, double tol,
                   double ch, double lowest_cam, const AlignOptions& opt, double& below_frac, Alignment& al) {
  const double V = static_cast<double>(a.voxels.size());
  const FinerFloor ff = FloorBelowSupport(cloud, u, al.floor_offset, tol, lowest_cam, opt);
  const double ff_below = ff.found ? ShareBelow(a, u, ff.offset, tol) : 1.0;
  if (!(ff.found && ff_below < below_frac)) return false;
  // Its share in the units of floor_share: the coarse voxels level with it facing up.
  std::size_t level = 0;
  for (std::size_t i = 0; i < a.voxels.size(); ++i)
    if (std::abs(u.dot(a.voxels[i].cast<double>()) - ff.offset) <= tol && a.voxel_normals[i].allFinite() &&
        std::abs(u.dot(a.voxel_normals[i].cast<double>())) >= ch)
      ++level;
  al.warnings.push_back("the lowest large horizontal support had " + std::to_string(static_cast<int>(100 * below_frac)) +
                        " % of the points below it: the floor is the lowest level of the finer plane analysis below it");
  al.floor_offset = ff.offset;
  al.floor_share = static_cast<double>(level) / V;
  below_frac = ff_below;
  al.floor_found = below_frac <= 0.03 && al.floor_share >= 0.02;
  return true;
}

// The cameras' heights above the floor in `al`.
void CameraHeightsAboveFloor(const std::vector<double>& cam_h, Alignment& al) {
  if (cam_h.empty()) return;
  al.cameras = cam_h.size();
  double sum = 0;
  al.min_camera_height = std::numeric_limits<double>::infinity();
  al.max_camera_height = -std::numeric_limits<double>::infinity();
  for (double h : cam_h) {
    const double z = h - al.floor_offset;
    sum += z;
    al.min_camera_height = std::min(al.min_camera_height, z);
    al.max_camera_height = std::max(al.max_camera_height, z);
  }
  al.mean_camera_height = sum / static_cast<double>(cam_h.size());
}

}  // namespace

void PlaceFloor(const PointCloud& cloud, const Reconstruction* cameras, const std::vector<PlaneInfo>& planes,
                const geometry::PlaneAnalysis& a, const Eigen::Vector3d& u, const AlignOptions& opt, Alignment& al) {
  const double V = static_cast<double>(a.voxels.size());
  const double tol = 3.0 * a.voxel;
  const double ch = std::cos(opt.horizontal_deg * kDeg);
  const std::vector<double> cam_h = CameraHeights(cameras, u);
  const double lowest_cam = cam_h.empty() ? std::numeric_limits<double>::infinity()
                                          : *std::min_element(cam_h.begin(), cam_h.end());
  const Support support = LowestSupport(planes, a, u, tol, ch, lowest_cam, !cam_h.empty(), al);
  al.floor_offset = support.offset;
  double below_frac = ShareBelow(a, u, al.floor_offset, tol);
  al.floor_share = support.weight / V;
  al.floor_found = below_frac <= 0.03 && support.weight >= 0.02 * V;
  bool finer = false;
  if (!al.floor_found && below_frac > 0.03 && opt.finer_floor_voxel_factor > 0)
    finer = UseFinerFloor(cloud, a, u, tol, ch, lowest_cam, opt, below_frac, al);
  if (!al.floor_found)
    al.warnings.push_back(finer ? "no clear floor: its level holds " + std::to_string(100 * al.floor_share).substr(0, 4) +
                                      " % of the cloud (2 % for a clear floor), " +
                                      std::to_string(static_cast<int>(100 * below_frac)) + " % lies below it"
                                : "no clear floor: using the lowest horizontal support (" +
                                      std::to_string(static_cast<int>(100 * below_frac)) +
                                      " % of the points lie below it)");
  CameraHeightsAboveFloor(cam_h, al);
}

}  // namespace metricsfm::align
