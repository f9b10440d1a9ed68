// EstimateAlignment: up from the cameras (when known) refined by the planes, or from the planes
// alone, then from the images' vertical edges when there are images; a Manhattan yaw; the floor
// as the lowest large horizontal plane below every camera (floor.cpp).
// All thresholds are angles, ratios or multiples of the cloud's own voxel size.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "align_steps.hpp"
#include "metricsfm/align.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/geometry/plane_analysis.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/progress.hpp"

namespace metricsfm {
namespace {

using align::kDeg;
using align::PlaneInfo;

// The plane analysis at the alignment's voxels. Sparse or noisy input (a sparse model's
// points3D) gives few voxels or little of them on planes: then again with finer voxels and more
// tolerant region growing, still all relative to the cloud, keeping the better of the two.
geometry::PlaneAnalysis AnalyseCloud(const PointCloud& cloud, const AlignOptions& opt, const std::string& source) {
  const geometry::PlaneAnalysisOptions ao =
      geometry::PlaneAnalysisOptionsOf(opt, opt.voxel_factor, opt.min_region_voxels);
  geometry::PlaneAnalysis a = geometry::AnalysePlanes(cloud.positions, ao, source);
  auto planar_share = [](const geometry::PlaneAnalysis& an) {
    double w = 0;
    for (const auto& r : an.regions)
      if (r.eigenvalues(0) <= 0.04 * r.eigenvalues(1)) w += static_cast<double>(r.voxels.size());
    return w / static_cast<double>(std::max<std::size_t>(1, an.voxels.size()));
  };
  if (a.voxels.size() < 2000 || planar_share(a) < 0.2) {
    geometry::PlaneAnalysisOptions fine = ao;
    fine.voxel_factor = std::min(ao.voxel_factor, 1.5);
    fine.smoothness_deg = 2 * ao.smoothness_deg;
    fine.curvature = 2 * ao.curvature;
    fine.min_region_voxels = std::max(8, ao.min_region_voxels / 2);
    geometry::PlaneAnalysis b = geometry::AnalysePlanes(cloud.positions, fine, source);
    if (planar_share(b) > planar_share(a) || (a.voxels.size() < 2000 && b.voxels.size() > 2 * a.voxels.size()))
      a = std::move(b);
  }
  return a;
}

// Throws kBadInput for a single plane: nothing but the plane's two sides to choose up from.
void RejectSinglePlane(const std::vector<PlaneInfo>& planes, const geometry::PlaneAnalysis& a,
                       const std::string& source) {
  const double V = static_cast<double>(a.voxels.size());
  const PlaneInfo* big = &planes[0];
  for (const auto& p : planes)
    if (p.weight > big->weight) big = &p;
  const double tol = 3.0 * a.voxel;
  double other = 0;
  for (const auto& p : planes)
    if (std::abs(p.normal.dot(big->normal)) < std::cos(10 * kDeg) ||
        std::abs(big->normal.dot(p.centroid - big->centroid)) > tol)
      other += p.weight;
  if (big->weight >= 0.5 * V && other < 0.03 * V)
    throw Error(ErrorKind::kBadInput, source + ": the cloud is a single plane (" +
                                          std::to_string(static_cast<long>(big->weight)) + " of " +
                                          std::to_string(a.voxels.size()) +
                                          " voxels): no walls, floor or furniture to tell up from down");
}

struct PlaneUp {
  Eigen::Vector3d u;
  double sign_margin = 1;  // without cameras: the margin of the sign vote
  double ambiguity = 0;    // without cameras: ManhattanUp's second-best score over the best
};

// Up from the cameras' up refined by the planes, or from the planes alone (sign by
// UpSignEvidence). Sets up_source, camera_plane_angle_deg and a warning when the cameras
// disagree.
PlaneUp UpFromPlanes(const std::vector<PlaneInfo>& planes, const geometry::PlaneAnalysis& a,
                     const std::optional<Eigen::Vector3d>& cam_up, const AlignOptions& opt, const std::string& source,
                     Alignment& al) {
  PlaneUp up;
  Eigen::Vector3d& u = up.u;
  u = cam_up ? *cam_up : align::ManhattanUp(planes, a, &up.ambiguity);
  double wh = 0;
  for (double window : {20.0, 10.0, opt.horizontal_deg}) u = align::RefineUp(planes, u, window, &wh);
  if (wh <= 0)
    throw Error(ErrorKind::kBadInput,
                source + ": no horizontal plane found" +
                    (cam_up ? std::string(" within ") + std::to_string(static_cast<int>(opt.horizontal_deg)) +
                                  " degrees of the cameras' up"
                            : std::string("")) +
                    ": cannot place a floor");
  if (cam_up) {
    if (u.dot(*cam_up) < 0) u = -u;
    al.up_source = "cameras+planes";
    al.camera_plane_angle_deg = std::acos(std::clamp(u.dot(*cam_up), -1.0, 1.0)) / kDeg;
    if (al.camera_plane_angle_deg > 5)
      al.warnings.push_back("planes and cameras disagree on up by " +
                            std::to_string(al.camera_plane_angle_deg).substr(0, 4) + " degrees");
  } else {
    up.sign_margin = align::UpSignEvidence(a, planes, u);
    if (up.sign_margin < 0) u = -u;
    up.sign_margin = std::abs(up.sign_margin);
    al.up_source = "planes";
  }
  u.normalize();
  return up;
}

// The images' vertical edges, where there are enough of them, measure up more precisely than
// the cloud's planes (see vertical_lines.cpp); the planes' up `u` only starts their fit.
void UpFromLines(const Reconstruction& cameras, const AlignOptions& opt, Eigen::Vector3d& u, Alignment& al) {
  VerticalLinesOptions lo = opt.lines;
  if (lo.threads <= 0) lo.threads = opt.threads;
  const VerticalLines vl = UpFromVerticalLines(cameras, opt.images, u, lo);
  if (vl.found) {
    al.line_plane_angle_deg = std::acos(std::clamp(vl.up.dot(u), -1.0, 1.0)) / kDeg;
    al.vertical_lines = vl.lines;
    al.vertical_line_images = vl.images;
    al.vertical_lines_sigma_deg = vl.sigma_deg;
    u = vl.up;  // on the side of the initial up
    al.up_source = "cameras+lines";
  } else {
    al.warnings.push_back("the images' vertical edges were not used: " + vl.reason);
  }
}

// Of the four wall directions, the one x goes along: the longer extent of the cloud, pointing to
// its heavier tail (mean beyond the median), so that the aligned frame, and the voxel grid of the
// segmentation, do not depend on how the input was turned.
Eigen::Vector3d OrientWallAxis(const geometry::PlaneAnalysis& a, const Eigen::Vector3d& u, Eigen::Vector3d ex) {
  auto stats = [&](const Eigen::Vector3d& d, double* ext, double* skew) {
    std::vector<double> h(a.voxels.size());
    double mean = 0;
    for (std::size_t i = 0; i < h.size(); ++i) mean += (h[i] = d.dot(a.voxels[i].cast<double>()));
    mean /= static_cast<double>(h.size());
    std::sort(h.begin(), h.end());
    *ext = h[h.size() - 1 - h.size() / 50] - h[h.size() / 50];
    *skew = mean - h[h.size() / 2];
  };
  double ext_x, skew_x, ext_y, skew_y;
  stats(ex, &ext_x, &skew_x);
  stats(u.cross(ex), &ext_y, &skew_y);
  if (ext_y > ext_x) ex = u.cross(ex), skew_x = skew_y;
  if (skew_x < 0) ex = -ex;
  return ex;
}

// The aligned x axis: with manhattan_yaw the dominant wall direction (angles modulo 90 degrees,
// averaged as 4 theta), else a fixed direction perpendicular to up.
Eigen::Vector3d XAxis(const std::vector<PlaneInfo>& planes, const geometry::PlaneAnalysis& a, const Eigen::Vector3d& u,
                      const AlignOptions& opt) {
  Eigen::Vector3d ref = std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Vector3d e1 = (ref - ref.dot(u) * u).normalized();
  Eigen::Vector3d e2 = u.cross(e1);
  Eigen::Vector3d ex = e1;
  if (!opt.manhattan_yaw) return ex;
  double cs = 0, sn = 0;
  const double sv = std::sin(opt.horizontal_deg * kDeg);
  for (const auto& p : planes) {
    if (std::abs(p.normal.dot(u)) > sv) continue;
    const double th = std::atan2(p.normal.dot(e2), p.normal.dot(e1));
    cs += p.weight * std::cos(4 * th);
    sn += p.weight * std::sin(4 * th);
  }
  if (cs != 0 || sn != 0) {
    const double th = std::atan2(sn, cs) / 4;
    ex = OrientWallAxis(a, u, std::cos(th) * e1 + std::sin(th) * e2);
  }
  return ex;
}

// Confidence: floor evidence, agreement of cameras and planes (or the margin of the sign vote
// without cameras), and the share of the cloud the Manhattan planes explain.
double Confidence(const std::vector<PlaneInfo>& planes, const geometry::PlaneAnalysis& a, const Eigen::Vector3d& u,
                  const AlignOptions& opt, const Alignment& al, bool have_cam_up, const PlaneUp& up) {
  const double V = static_cast<double>(a.voxels.size());
  const double ch = std::cos(opt.horizontal_deg * kDeg);
  double manhattan = 0;
  const double sv = std::sin(opt.horizontal_deg * kDeg);
  for (const auto& p : planes) {
    const double d = std::abs(p.normal.dot(u));
    if (d >= ch || d <= sv) manhattan += p.weight;
  }
  double conf = al.floor_found ? 1.0 : 0.5;
  if (have_cam_up)
    conf *= std::exp(-std::pow(al.camera_plane_angle_deg / 5.0, 2));
  else
    conf *= (0.5 + 0.5 * std::min(1.0, 2 * up.sign_margin)) * std::min(1.0, 2 * (1 - up.ambiguity));
  conf *= std::min(1.0, 0.5 + manhattan / V);
  return std::clamp(conf, 0.0, 1.0);
}

}  // namespace

PointCloud CloudFromModel(const Reconstruction& model) {
  PointCloud c;
  c.reserve(model.points3D.size());
  c.colors.reserve(model.points3D.size());
  for (const auto& [id, p] : model.points3D) {
    c.positions.push_back(p.xyz.cast<float>());
    c.colors.push_back(p.rgb);
  }
  return c;
}

PointCloud ApplyAlignment(const PointCloud& cloud, const Alignment& al) {
  PointCloud out = cloud;
  const Eigen::Matrix3f R = al.rotation.cast<float>();
  const Eigen::Vector3f off(0, 0, static_cast<float>(al.floor_offset));
  for (auto& p : out.positions) p = R * p - off;
  for (auto& n : out.normals) n = R * n;
  return out;
}

Alignment EstimateAlignment(const PointCloud& cloud, const Reconstruction* cameras, const AlignOptions& opt,
                            const std::string& source) {
  cloud.Validate(source);
  const geometry::PlaneAnalysis a = AnalyseCloud(cloud, opt, source);
  Alignment al;
  al.points = a.finite_points;
  al.nonfinite_points = cloud.size() - a.finite_points;
  if (al.nonfinite_points > 0)
    al.warnings.push_back(source + ": " + std::to_string(al.nonfinite_points) +
                          " points with NaN or infinite coordinates skipped");
  const std::vector<PlaneInfo> planes = align::PlanarRegions(a);
  if (planes.empty())
    throw Error(ErrorKind::kBadInput, source + ": no planar surface found (" + std::to_string(a.voxels.size()) +
                                          " voxels, no region passed the smoothness test)");
  RejectSinglePlane(planes, a, source);

  const std::optional<Eigen::Vector3d> cam_up = cameras ? CameraUp(*cameras) : std::nullopt;
  const PlaneUp up = UpFromPlanes(planes, a, cam_up, opt, source, al);
  Eigen::Vector3d u = up.u;
  if (cameras && !opt.images.empty()) UpFromLines(*cameras, opt, u, al);
  al.up_input = u;

  const Eigen::Vector3d ex = XAxis(planes, a, u, opt);
  const Eigen::Vector3d ey = u.cross(ex);
  al.rotation.row(0) = ex.transpose();
  al.rotation.row(1) = ey.transpose();
  al.rotation.row(2) = u.transpose();

  align::PlaceFloor(cloud, cameras, planes, a, u, opt, al);
  al.confidence = Confidence(planes, a, u, opt, al, cam_up.has_value(), up);
  return al;
}

AlignedScene AlignAndSegment(const PointCloud& cloud, const Reconstruction* cameras, const AlignOptions& align_options,
                             const SegmentOptions& segment_options, const std::string& source) {
  Progress progress("align", 3);
  AlignedScene scene;
  scene.alignment = EstimateAlignment(cloud, cameras, align_options, source);
  progress.Advance();
  scene.cloud = ApplyAlignment(cloud, scene.alignment);
  progress.Advance();
  SegmentOptions so = segment_options;
  if (scene.alignment.cameras > 0) so.min_ceiling_height = std::max(so.min_ceiling_height, scene.alignment.max_camera_height);
  scene.segmentation = SegmentPlanes(scene.cloud, so, source);
  if (!scene.cloud.has_normals()) {
    scene.cloud.normals = scene.segmentation.point_normals;
    for (auto& n : scene.cloud.normals)
      if (!n.allFinite()) n.setZero();
  }
  progress.Advance();
  progress.Finish();
  return scene;
}


}  // namespace metricsfm
