// Up from the images' vertical edges: the vertical vanishing direction of a posed image set.
// A straight image segment and the camera centre span a plane (its interpretation plane); the
// segment is the image of a vertical 3D edge exactly when that plane contains the up direction.
// So up is the direction most nearly perpendicular to the planes' normals (in world coordinates)
// of the segments that are vertical: a robust smallest-eigenvector fit, started from an estimate
// within a few degrees (the cameras' and planes' up) and narrowed to the true verticals.
//
// Why: door frames, wall corners, shelves and furniture legs are plumb to a fraction of a degree,
// and their images are measured to a fraction of a pixel, where an MVS cloud's large planes
// carry the reconstruction's own bends (on the TUM office the desk tops and the walls of the
// dense cloud disagree with each other by 2.5 degrees; their vertical edges agree with the
// motion capture to 0.3-0.5 degrees).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <omp.h>

#include "metricsfm/align.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/progress.hpp"

namespace metricsfm {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Segment {
  Eigen::Vector3d m;  // unit normal of the interpretation plane, world frame
  double weight;      // length in pixels of the original image
  std::size_t image;  // index into the list of images used
};

// LSD segments of one image, at most max_size pixels on its longer side, as interpretation-plane
// normals in the world frame. Endpoints go through the camera model, so any COLMAP model (and
// its distortion) is handled; OpenCV's pixel centres are at integers, COLMAP's at +0.5.
std::vector<Segment> ImageSegments(const cv::Mat& gray, const Camera& camera, const Image& image,
                                   const VerticalLinesOptions& o, std::size_t index) {
  cv::Mat work = gray;
  double factor = 1;
  const int longer = std::max(gray.cols, gray.rows);
  if (o.max_image_size > 0 && longer > o.max_image_size) {
    factor = static_cast<double>(longer) / o.max_image_size;
    cv::resize(gray, work, cv::Size(), 1 / factor, 1 / factor, cv::INTER_AREA);
  }
  cv::Ptr<cv::LineSegmentDetector> lsd = cv::createLineSegmentDetector(cv::LSD_REFINE_STD);
  std::vector<cv::Vec4f> lines;
  lsd->detect(work, lines);
  const Eigen::Matrix3d Rt = image.RotationWorldToCamera().transpose();
  std::vector<Segment> out;
  for (const auto& l : lines) {
    const Eigen::Vector2d a((l[0] + 0.5) * factor, (l[1] + 0.5) * factor);
    const Eigen::Vector2d b((l[2] + 0.5) * factor, (l[3] + 0.5) * factor);
    const double len = (a - b).norm();
    if (len < o.min_length_px) continue;
    Eigen::Vector3d m = camera.Unproject(a).cross(camera.Unproject(b));
    if (!(m.norm() > 1e-12)) continue;
    out.push_back({(Rt * m).normalized(), len, index});
  }
  return out;
}

// Smallest eigenvector of sum w m m^T over the segments within `window` of perpendicular to u.
Eigen::Vector3d FitWithin(const std::vector<Segment>& segs, const Eigen::Vector3d& u, double window_rad,
                          bool tukey, Eigen::Matrix3d* info) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  const double s = std::sin(window_rad);
  for (const auto& g : segs) {
    const double r = g.m.dot(u);
    if (std::abs(r) >= s) continue;
    const double t = tukey ? std::pow(1 - (r / s) * (r / s), 2) : 1.0;
    M += g.weight * t * g.m * g.m.transpose();
  }
  *info = M;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  Eigen::Vector3d v = es.eigenvectors().col(0);
  return v.dot(u) < 0 ? -v : v;
}

}  // namespace

VerticalLines UpFromVerticalLines(const Reconstruction& model, const std::filesystem::path& images,
                                  const Eigen::Vector3d& initial_up, const VerticalLinesOptions& o) {
  std::vector<const Image*> list;
  for (const auto& [id, im] : model.images)
    if (model.cameras.count(im.camera_id)) list.push_back(&im);
  VerticalLines result;
  std::vector<std::vector<Segment>> per_image(list.size());
  Progress progress("align: image lines", list.size());
#pragma omp parallel for schedule(dynamic) num_threads(o.threads > 0 ? o.threads : omp_get_max_threads())
  for (std::size_t i = 0; i < list.size(); ++i) {
    const Image& im = *list[i];
    const Camera& cam = model.cameras.at(im.camera_id);
    // Raw pixels, as COLMAP and our features read them (no EXIF rotation).
    // An unreadable or corrupt image only loses its edges (nothing may leave the parallel loop).
    const std::filesystem::path file = images / im.name;
    try {
      std::error_code ec;
      const cv::Mat gray = std::filesystem::is_regular_file(file, ec)
                               ? cv::imread(file.string(), cv::IMREAD_GRAYSCALE | cv::IMREAD_IGNORE_ORIENTATION)
                               : cv::Mat();
      if (!gray.empty() && static_cast<std::uint64_t>(gray.cols) == cam.width &&
          static_cast<std::uint64_t>(gray.rows) == cam.height)
        per_image[i] = ImageSegments(gray, cam, im, o, i);
    } catch (const std::exception&) {
      per_image[i].clear();
    }
#pragma omp critical
    progress.Advance();
  }
  progress.Finish();
  std::vector<Segment> segs;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (per_image[i].empty()) continue;
    ++result.images_read;
    segs.insert(segs.end(), per_image[i].begin(), per_image[i].end());
  }
  result.segments = segs.size();
  if (segs.empty()) {
    result.reason = result.images_read == 0 ? "no image could be read at its camera's size" : "no straight edge found";
    return result;
  }

  // Narrowing windows with hard cut-offs, then Tukey's biweight at the final window until it
  // settles: a window cannot move the estimate further than the window itself.
  Eigen::Vector3d u = initial_up.normalized();
  Eigen::Matrix3d info;
  for (double w : {o.start_window_deg, 0.6 * o.start_window_deg, 0.4 * o.start_window_deg})
    if (w > o.inlier_deg) u = FitWithin(segs, u, w * kDeg, false, &info);
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector3d v = FitWithin(segs, u, o.inlier_deg * kDeg, true, &info);
    const double step = std::acos(std::clamp(v.dot(u), -1.0, 1.0));
    u = v;
    if (step < 1e-5) break;
  }

  // Inliers, the images they come from, and the fit's spread and uncertainty: residual angles'
  // weighted rms, over the square root of the information in the plane perpendicular to up.
  const double s = std::sin(o.inlier_deg * kDeg);
  std::vector<char> has(list.size(), 0);
  double sw = 0, swr2 = 0;
  for (const auto& g : segs) {
    const double r = g.m.dot(u);
    if (std::abs(r) >= s) continue;
    ++result.lines;
    has[g.image] = 1;
    sw += g.weight;
    swr2 += g.weight * r * r;
  }
  for (char h : has) result.images += h;
  if (result.lines == 0) {
    result.reason = "no vertical edge found";
    return result;
  }
  const double rms = std::sqrt(swr2 / sw);
  Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  Eigen::Matrix2d tangent;
  tangent << e1.dot(info * e1), e1.dot(info * e2), e2.dot(info * e1), e2.dot(info * e2);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(tangent);
  // Inliers' weights are pixels: an effective count of sw / mean length makes the information
  // that of `lines` independent measurements of rms spread each.
  const double mean_len = sw / static_cast<double>(result.lines);
  const double lmin = std::max(es.eigenvalues()(0), 1e-30) / mean_len;
  result.rms_deg = rms / kDeg;
  result.sigma_deg = rms / std::sqrt(lmin) / kDeg;
  result.conditioning = es.eigenvalues()(0) / std::max(es.eigenvalues()(1), 1e-30);
  result.up = u;
  if (result.lines < static_cast<std::size_t>(o.min_lines))
    result.reason = std::to_string(result.lines) + " vertical edges (" + std::to_string(o.min_lines) + " needed)";
  else if (result.images < static_cast<std::size_t>(o.min_images))
    result.reason = "vertical edges in " + std::to_string(result.images) + " images (" + std::to_string(o.min_images) + " needed)";
  else if (result.conditioning < o.min_conditioning)
    result.reason = "the vertical edges lie in too narrow a range of directions";
  else
    result.found = true;
  return result;
}

}  // namespace metricsfm
