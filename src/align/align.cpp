// EstimateAlignment: up from the cameras (when known) refined by the planes, or from the planes
// alone, then from the images' vertical edges when there are images; a Manhattan yaw; the floor
// as the lowest large horizontal plane below every camera.
// All thresholds are angles, ratios or multiples of the cloud's own voxel size.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "../segment/planes.hpp"
#include "metricsfm/align.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/progress.hpp"

namespace metricsfm {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct PlaneInfo {
  Eigen::Vector3d normal, centroid;
  double weight;  // voxels: proportional to area, as the voxels sample surfaces evenly
  int region;
};

// Regions that are planes: rms thickness below a fifth of their smaller in-plane spread.
std::vector<PlaneInfo> PlanarRegions(const planes::Analysis& a) {
  std::vector<PlaneInfo> out;
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    const auto& reg = a.regions[r];
    if (reg.eigenvalues(0) > 0.04 * reg.eigenvalues(1)) continue;
    out.push_back({reg.normal, reg.centroid, static_cast<double>(reg.voxels.size()), static_cast<int>(r)});
  }
  return out;
}

// Least squares up for planes classified around `u`: horizontal normals parallel to it,
// vertical ones perpendicular: the top eigenvector of sum_h w n n^T - sum_v w n n^T.
Eigen::Vector3d RefineUp(const std::vector<PlaneInfo>& planes, Eigen::Vector3d u, double window_deg,
                         double* horizontal_weight) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  double wh = 0;
  const double c = std::cos(window_deg * kDeg), s = std::sin(window_deg * kDeg);
  for (const auto& p : planes) {
    const double d = std::abs(p.normal.dot(u));
    if (d >= c) {
      A += p.weight * p.normal * p.normal.transpose();
      wh += p.weight;
    } else if (d <= s) {
      A -= p.weight * p.normal * p.normal.transpose();
    }
  }
  *horizontal_weight = wh;
  if (wh <= 0) return u;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
  Eigen::Vector3d v = es.eigenvectors().col(2).normalized();
  return v.dot(u) < 0 ? -v : v;
}

// Sign of up without cameras: furniture stands on the floor, so the horizontal surfaces and the
// bulk of the points between floor and ceiling sit in the lower part of the room. Returns a
// margin in [-1, 1]; positive means `u` points up.
double UpSignEvidence(const planes::Analysis& a, const std::vector<PlaneInfo>& planes, const Eigen::Vector3d& u) {
  std::vector<double> h(a.voxels.size());
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = u.dot(a.voxels[i].cast<double>());
  std::vector<double> sorted = h;
  std::sort(sorted.begin(), sorted.end());
  const double lo = sorted[sorted.size() / 100], hi = sorted[sorted.size() - 1 - sorted.size() / 100];
  const double mid = 0.5 * (lo + hi), band = 0.1 * (hi - lo);
  const double c = std::cos(10 * kDeg);
  double h_low = 0, h_high = 0;  // horizontal surfaces strictly between the extremes
  for (const auto& p : planes) {
    if (std::abs(p.normal.dot(u)) < c) continue;
    const double z = u.dot(p.centroid);
    if (z < lo + band || z > hi - band) continue;
    (z < mid ? h_low : h_high) += p.weight;
  }
  double m_low = 0, m_high = 0;  // all voxels strictly between the extremes
  for (double z : h) {
    if (z < lo + band || z > hi - band) continue;
    (z < mid ? m_low : m_high) += 1;
  }
  const double hs = h_low + h_high > 0 ? (h_low - h_high) / (h_low + h_high) : 0;
  const double ms = m_low + m_high > 0 ? (m_low - m_high) / (m_low + m_high) : 0;
  return std::abs(hs) > 0.2 ? hs : 0.5 * hs + 0.5 * ms;
}

// Without cameras: the axis of the dominant Manhattan frame that is most likely up. Each large
// plane's normal is a candidate, scored by the area parallel or perpendicular to it; of the
// best frame's (up to) three axes, up is the one with the most parallel area per extent of the
// cloud along it (rooms are lower than they are wide, and floor, ceiling and furniture tops
// add up to more area than a pair of walls), weighted by how lopsided the furniture is along
// it (furniture stands on the floor; it lines both walls of a pair). `ambiguity` gets the
// second-best score over the best.
Eigen::Vector3d ManhattanUp(const std::vector<PlaneInfo>& planes, const planes::Analysis& a, double* ambiguity) {
  const double c = std::cos(10 * kDeg), s = std::sin(10 * kDeg);
  auto support = [&](const Eigen::Vector3d& u, double* parallel) {
    double par = 0, perp = 0;
    for (const auto& p : planes) {
      const double d = std::abs(p.normal.dot(u));
      if (d >= c) par += p.weight;
      if (d <= s) perp += p.weight;
    }
    if (parallel) *parallel = par;
    return par + perp;
  };
  const std::size_t cands = std::min<std::size_t>(planes.size(), 12);
  std::vector<std::size_t> order(planes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t l, std::size_t r) { return planes[l].weight > planes[r].weight; });
  double best = -1;
  Eigen::Vector3d axis0 = planes[order[0]].normal;
  for (std::size_t k = 0; k < cands; ++k) {
    const double sc = support(planes[order[k]].normal, nullptr);
    if (sc > best) best = sc, axis0 = planes[order[k]].normal;
  }
  // The other axes: the largest plane perpendicular to axis0, then the cross product.
  std::vector<Eigen::Vector3d> axes{axis0};
  for (std::size_t k : order)
    if (std::abs(planes[k].normal.dot(axis0)) <= s) {
      Eigen::Vector3d b = planes[k].normal - planes[k].normal.dot(axis0) * axis0;
      b.normalize();
      axes.push_back(b);
      axes.push_back(axis0.cross(b).normalized());
      break;
    }
  auto extent = [&](const Eigen::Vector3d& u) {
    std::vector<double> h(a.voxels.size());
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = u.dot(a.voxels[i].cast<double>());
    std::sort(h.begin(), h.end());
    return std::max(1e-30, h[h.size() - 1 - h.size() / 100] - h[h.size() / 100]);
  };
  double best_score = -1, second = 0;
  Eigen::Vector3d up = axis0;
  for (const auto& ax : axes) {
    double par = 0;
    support(ax, &par);
    const double e = extent(ax);
    const double score = par / (e * e) * (0.25 + std::abs(UpSignEvidence(a, planes, ax)));
    if (score > best_score) {
      second = std::max(second, best_score);
      best_score = score, up = ax;
    } else {
      second = std::max(second, score);
    }
  }
  *ambiguity = best_score > 0 ? std::max(0.0, second) / best_score : 1;
  return up;
}

// The plane analysis's options from the alignment's, at the given voxel factor.
planes::AnalysisOptions AnalysisOptionsOf(const AlignOptions& opt, double voxel_factor) {
  planes::AnalysisOptions ao;
  ao.k_neighbors = opt.k_neighbors;
  ao.voxel_factor = voxel_factor;
  ao.smoothness_deg = opt.smoothness_deg;
  ao.curvature = opt.curvature;
  ao.min_region_voxels = opt.min_region_voxels;
  ao.threads = opt.threads;
  return ao;
}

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
  const planes::AnalysisOptions ao = AnalysisOptionsOf(opt, opt.finer_floor_voxel_factor);
  planes::Analysis a;
  try {
    a = planes::Analyse(below, ao, "points below the lowest support");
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
  const planes::AnalysisOptions ao = AnalysisOptionsOf(opt, opt.voxel_factor);
  planes::Analysis a = planes::Analyse(cloud.positions, ao, source);
  // Sparse or noisy input (a sparse model's points3D): few voxels or little of them on planes.
  // Then finer voxels and more tolerant region growing, still all relative to the cloud.
  auto planar_share = [](const planes::Analysis& an) {
    double w = 0;
    for (const auto& r : an.regions)
      if (r.eigenvalues(0) <= 0.04 * r.eigenvalues(1)) w += static_cast<double>(r.voxels.size());
    return w / static_cast<double>(std::max<std::size_t>(1, an.voxels.size()));
  };
  if (a.voxels.size() < 2000 || planar_share(a) < 0.2) {
    planes::AnalysisOptions fine = ao;
    fine.voxel_factor = std::min(ao.voxel_factor, 1.5);
    fine.smoothness_deg = 2 * ao.smoothness_deg;
    fine.curvature = 2 * ao.curvature;
    fine.min_region_voxels = std::max(8, ao.min_region_voxels / 2);
    planes::Analysis b = planes::Analyse(cloud.positions, fine, source);
    if (planar_share(b) > planar_share(a) || (a.voxels.size() < 2000 && b.voxels.size() > 2 * a.voxels.size()))
      a = std::move(b);
  }

  Alignment al;
  al.points = a.finite_points;
  al.nonfinite_points = cloud.size() - a.finite_points;
  if (al.nonfinite_points > 0)
    al.warnings.push_back(source + ": " + std::to_string(al.nonfinite_points) +
                          " points with NaN or infinite coordinates skipped");

  const std::vector<PlaneInfo> planes = PlanarRegions(a);
  const double V = static_cast<double>(a.voxels.size());
  if (planes.empty())
    throw Error(ErrorKind::kBadInput, source + ": no planar surface found (" + std::to_string(a.voxels.size()) +
                                          " voxels, no region passed the smoothness test)");

  // A single plane: nothing but the plane's two sides to choose up from.
  {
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

  std::optional<Eigen::Vector3d> cam_up = cameras ? CameraUp(*cameras) : std::nullopt;
  double ambiguity = 0;
  Eigen::Vector3d u = cam_up ? *cam_up : ManhattanUp(planes, a, &ambiguity);
  double wh = 0;
  for (double window : {20.0, 10.0, opt.horizontal_deg}) u = RefineUp(planes, u, window, &wh);
  if (wh <= 0)
    throw Error(ErrorKind::kBadInput,
                source + ": no horizontal plane found" +
                    (cam_up ? std::string(" within ") + std::to_string(static_cast<int>(opt.horizontal_deg)) +
                                  " degrees of the cameras' up"
                            : std::string("")) +
                    ": cannot place a floor");
  double sign_margin = 1;
  if (cam_up) {
    if (u.dot(*cam_up) < 0) u = -u;
    al.up_source = "cameras+planes";
    al.camera_plane_angle_deg = std::acos(std::clamp(u.dot(*cam_up), -1.0, 1.0)) / kDeg;
    if (al.camera_plane_angle_deg > 5)
      al.warnings.push_back("planes and cameras disagree on up by " +
                            std::to_string(al.camera_plane_angle_deg).substr(0, 4) + " degrees");
  } else {
    sign_margin = UpSignEvidence(a, planes, u);
    if (sign_margin < 0) u = -u;
    sign_margin = std::abs(sign_margin);
    al.up_source = "planes";
  }
  u.normalize();
  // The images' vertical edges, where there are enough of them, measure up more precisely than
  // the cloud's planes (see vertical_lines.cpp); the planes' up only starts their fit.
  if (cameras && !opt.images.empty()) {
    VerticalLinesOptions lo = opt.lines;
    if (lo.threads <= 0) lo.threads = opt.threads;
    const VerticalLines vl = UpFromVerticalLines(*cameras, opt.images, u, lo);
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
  al.up_input = u;

  // Yaw: the dominant wall direction (angles modulo 90 degrees, averaged as 4 theta).
  Eigen::Vector3d ref = std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Vector3d e1 = (ref - ref.dot(u) * u).normalized();
  Eigen::Vector3d e2 = u.cross(e1);
  Eigen::Vector3d ex = e1;
  if (opt.manhattan_yaw) {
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
      ex = std::cos(th) * e1 + std::sin(th) * e2;
      // Of the four wall directions, x goes along the longer extent of the cloud, pointing to
      // its heavier tail (mean beyond the median), so that the aligned frame, and the voxel
      // grid of the segmentation, do not depend on how the input was turned.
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
    }
  }
  const Eigen::Vector3d ey = u.cross(ex);
  al.rotation.row(0) = ex.transpose();
  al.rotation.row(1) = ey.transpose();
  al.rotation.row(2) = u.transpose();

  // Floor: the lowest large horizontal plane below every camera.
  const double tol = 3.0 * a.voxel;
  const double ch = std::cos(opt.horizontal_deg * kDeg);
  std::vector<double> cam_h;
  if (cameras)
    for (const auto& [id, im] : cameras->images) cam_h.push_back(u.dot(im.ProjectionCenter()));
  const double lowest_cam = cam_h.empty() ? std::numeric_limits<double>::infinity()
                                          : *std::min_element(cam_h.begin(), cam_h.end());
  std::vector<const PlaneInfo*> horiz, below_cams;
  for (const auto& p : planes)
    if (std::abs(p.normal.dot(u)) >= ch) {
      horiz.push_back(&p);
      if (u.dot(p.centroid) < lowest_cam - tol) below_cams.push_back(&p);
    }
  if (below_cams.empty()) {
    below_cams = horiz;
    if (!cam_h.empty()) al.warnings.push_back("no horizontal plane lies below every camera");
  }
  double wmax = 0;
  for (const auto* p : below_cams) wmax = std::max(wmax, p->weight);
  const PlaneInfo* floor = nullptr;
  for (const auto* p : below_cams)
    if (p->weight >= 0.1 * wmax && (!floor || u.dot(p->centroid) < u.dot(floor->centroid))) floor = p;
  // The floor's height: median over the voxels of every horizontal plane level with it (a floor
  // seen in parts, between furniture).
  std::vector<double> fh;
  const double f0 = u.dot(floor->centroid);
  double floor_weight = 0;
  for (const auto* p : below_cams) {
    if (std::abs(u.dot(p->centroid) - f0) > tol) continue;
    floor_weight += p->weight;
    for (int v : a.regions[static_cast<std::size_t>(p->region)].voxels)
      fh.push_back(u.dot(a.voxels[static_cast<std::size_t>(v)].cast<double>()));
  }
  std::nth_element(fh.begin(), fh.begin() + static_cast<long>(fh.size() / 2), fh.end());
  al.floor_offset = fh[fh.size() / 2];
  auto share_below = [&](double h) {
    std::size_t below = 0;
    for (const auto& v : a.voxels)
      if (u.dot(v.cast<double>()) < h - tol) ++below;
    return static_cast<double>(below) / V;
  };
  double below_frac = share_below(al.floor_offset);
  al.floor_share = floor_weight / V;
  al.floor_found = below_frac <= 0.03 && floor_weight >= 0.02 * V;
  bool finer = false;
  if (!al.floor_found && below_frac > 0.03 && opt.finer_floor_voxel_factor > 0) {
    const FinerFloor ff = FloorBelowSupport(cloud, u, al.floor_offset, tol, lowest_cam, opt);
    const double ff_below = ff.found ? share_below(ff.offset) : 1.0;
    if (ff.found && ff_below < below_frac) {
      // Its share in the units of floor_share: the coarse voxels level with it facing up.
      std::size_t level = 0;
      for (std::size_t i = 0; i < a.voxels.size(); ++i)
        if (std::abs(u.dot(a.voxels[i].cast<double>()) - ff.offset) <= tol && a.voxel_normals[i].allFinite() &&
            std::abs(u.dot(a.voxel_normals[i].cast<double>())) >= ch)
          ++level;
      al.warnings.push_back("the lowest large horizontal support had " +
                            std::to_string(static_cast<int>(100 * below_frac)) +
                            " % of the points below it: the floor is the lowest level of the finer plane analysis below it");
      al.floor_offset = ff.offset;
      al.floor_share = static_cast<double>(level) / V;
      below_frac = ff_below;
      al.floor_found = below_frac <= 0.03 && al.floor_share >= 0.02;
      finer = true;
    }
  }
  if (!al.floor_found)
    al.warnings.push_back(finer ? "no clear floor: its level holds " + std::to_string(100 * al.floor_share).substr(0, 4) +
                                      " % of the cloud (2 % for a clear floor), " +
                                      std::to_string(static_cast<int>(100 * below_frac)) + " % lies below it"
                                : "no clear floor: using the lowest horizontal support (" +
                                      std::to_string(static_cast<int>(100 * below_frac)) +
                                      " % of the points lie below it)");

  if (!cam_h.empty()) {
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

  // Confidence: floor evidence, agreement of cameras and planes (or the margin of the sign
  // vote without cameras), and the share of the cloud the Manhattan planes explain.
  double manhattan = 0;
  const double sv = std::sin(opt.horizontal_deg * kDeg);
  for (const auto& p : planes) {
    const double d = std::abs(p.normal.dot(u));
    if (d >= ch || d <= sv) manhattan += p.weight;
  }
  double conf = al.floor_found ? 1.0 : 0.5;
  if (cam_up)
    conf *= std::exp(-std::pow(al.camera_plane_angle_deg / 5.0, 2));
  else
    conf *= (0.5 + 0.5 * std::min(1.0, 2 * sign_margin)) * std::min(1.0, 2 * (1 - ambiguity));
  conf *= std::min(1.0, 0.5 + manhattan / V);
  al.confidence = std::clamp(conf, 0.0, 1.0);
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
