// Loading the undistorted workspace for our stereo, and choosing each view's source views and
// depth range from the sparse model (co-visibility and triangulation angle).
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "metricsfm/error.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "mvs.hpp"

namespace fs = std::filesystem;

namespace metricsfm::dense {
namespace {

// Pinhole intrinsics of an undistorted camera (image_undistorter writes PINHOLE).
Eigen::Matrix3f Intrinsics(const Camera& cam, const fs::path& source) {
  const auto& p = cam.params;
  Eigen::Matrix3f K = Eigen::Matrix3f::Identity();
  // image_undistorter writes PINHOLE, but keeps a camera whose distortion is exactly zero as it is.
  auto zero_from = [&](std::size_t i) {
    for (; i < p.size(); ++i)
      if (p[i] != 0) return false;
    return true;
  };
  const CameraModelId m = cam.model;
  if (m == CameraModelId::kPinhole || (m == CameraModelId::kOpenCV && zero_from(4)) ||
      (m == CameraModelId::kFullOpenCV && zero_from(4))) {
    K << float(p[0]), 0, float(p[2]), 0, float(p[1]), float(p[3]), 0, 0, 1;
  } else if (m == CameraModelId::kSimplePinhole || ((m == CameraModelId::kSimpleRadial || m == CameraModelId::kRadial) &&
                                                     zero_from(3))) {
    K << float(p[0]), 0, float(p[1]), 0, float(p[0]), float(p[2]), 0, 0, 1;
  } else {
    ThrowBadInput(source.string(), "camera " + std::to_string(cam.camera_id),
                  std::string("model ") + std::string(cam.Info().name) +
                      " is not undistorted (PINHOLE expected; run colmap image_undistorter)");
  }
  return K;
}

// How much a pair of rays at `angle` (radians) helps depth: nothing when nearly parallel,
// full from min_angle up to 30 degrees, less beyond (appearance changes, occlusions).
double AngleWeight(double angle, double min_angle) {
  const double deg = angle * 180.0 / M_PI;
  if (deg < 0.5 * min_angle) return 0;
  if (deg < min_angle) return (deg - 0.5 * min_angle) / (0.5 * min_angle);
  if (deg <= 30) return 1;
  return std::max(0.0, 1 - (deg - 30) / 30);
}

}  // namespace

std::vector<View> LoadViews(const fs::path& dense_dir, const MvsOptions& opt) {
  const DenseLayout layout{dense_dir};
  if (!HasModel(layout.sparse()))
    ThrowBadInput(layout.sparse().string(), "", "no undistorted model (run colmap image_undistorter first)");
  const Reconstruction model = ReadModel(layout.sparse());
  if (model.images.size() < 2)
    ThrowBadInput(layout.sparse().string(), "", "multi-view stereo needs at least 2 images, the model has " +
                                                    std::to_string(model.images.size()));
  std::vector<View> views;
  std::vector<std::uint32_t> ids;
  std::vector<Eigen::Vector3d> centers;
  std::unordered_map<std::uint32_t, int> index_of;
  for (const auto& [id, im] : model.images) {
    const Camera& cam = model.cameras.at(im.camera_id);
    View v;
    v.name = im.name;
    const fs::path path = layout.images() / im.name;
    cv::Mat img = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) ThrowBadInput(path.string(), "", "cannot read the undistorted image");
    double s = 1.0;
    const int longer = std::max(img.cols, img.rows);
    if (opt.max_image_size > 0 && longer > opt.max_image_size) s = double(opt.max_image_size) / longer;
    if (opt.max_image_scale > 0) s = std::min(s, opt.max_image_scale);
    v.width = std::max(1, int(std::lround(img.cols * s)));
    v.height = std::max(1, int(std::lround(img.rows * s)));
    cv::Mat small;
    if (v.width != img.cols || v.height != img.rows)
      cv::resize(img, small, cv::Size(v.width, v.height), 0, 0, cv::INTER_AREA);
    else
      small = img;
    small.convertTo(v.gray, CV_32F, 1.0 / 255.0);
    // COLMAP's fusion scales K by map size over image size, per axis; so do we.
    const float sx = float(v.width) / float(cam.width), sy = float(v.height) / float(cam.height);
    Eigen::Matrix3f K = Intrinsics(cam, layout.sparse());
    K.row(0) *= sx;
    K.row(1) *= sy;
    v.K = K;
    v.Kinv = K.inverse();
    v.R = im.RotationWorldToCamera().cast<float>();
    v.t = im.tvec.cast<float>();
    index_of[id] = int(views.size());
    ids.push_back(id);
    centers.push_back(im.ProjectionCenter());
    views.push_back(std::move(v));
  }

  // Co-visibility: for every pair of views sharing sparse points, a score summing each shared
  // point's triangulation-angle weight.
  const int n = int(views.size());
  std::vector<std::map<int, double>> score(static_cast<std::size_t>(n));
  std::vector<std::vector<float>> depths(static_cast<std::size_t>(n));
  const double min_angle = opt.min_triangulation_angle_deg;
  for (const auto& [pid, pt] : model.points3D) {
    std::vector<int> seen;
    for (const auto& te : pt.track) {
      auto it = index_of.find(te.image_id);
      if (it != index_of.end() && (seen.empty() || seen.back() != it->second)) seen.push_back(it->second);
    }
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    for (int a : seen) {
      const View& v = views[static_cast<std::size_t>(a)];
      const float z = (v.R * pt.xyz.cast<float>() + v.t).z();
      if (z > 0) depths[static_cast<std::size_t>(a)].push_back(z);
    }
    for (std::size_t i = 0; i < seen.size(); ++i)
      for (std::size_t j = i + 1; j < seen.size(); ++j) {
        const int a = seen[i], b = seen[j];
        const Eigen::Vector3d ra = (pt.xyz - centers[static_cast<std::size_t>(a)]).normalized();
        const Eigen::Vector3d rb = (pt.xyz - centers[static_cast<std::size_t>(b)]).normalized();
        const double w = AngleWeight(std::acos(std::clamp(ra.dot(rb), -1.0, 1.0)), min_angle);
        if (w <= 0) continue;
        score[static_cast<std::size_t>(a)][b] += w;
        score[static_cast<std::size_t>(b)][a] += w;
      }
  }
  for (int i = 0; i < n; ++i) {
    View& v = views[static_cast<std::size_t>(i)];
    std::vector<std::pair<double, int>> ranked;
    for (const auto& [j, s] : score[static_cast<std::size_t>(i)])
      if (s >= 5) ranked.emplace_back(s, j);
    std::sort(ranked.rbegin(), ranked.rend());
    for (std::size_t k = 0; k < ranked.size() && int(k) < opt.num_sources; ++k) v.sources.push_back(ranked[k].second);
    auto& d = depths[static_cast<std::size_t>(i)];
    if (d.size() >= 3) {
      std::sort(d.begin(), d.end());
      const float lo = d[d.size() / 50], hi = d[d.size() - 1 - d.size() / 50];
      v.depth_min = 0.5f * lo;
      v.depth_max = 1.5f * hi;
    }
  }
  return views;
}

}  // namespace metricsfm::dense
