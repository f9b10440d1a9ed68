// Reference camera poses (COLMAP model, Strecha gt_dense_cameras, synthetic truth.json, TUM
// trajectory), matching them to the model's images, and the rigid / similarity fits.
#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "metricsfm/error.hpp"
#include "metricsfm/eval.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/reconstruction.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

std::string FileName(const std::string& name) { return fs::path(name).filename().string(); }
std::string Stem(const std::string& name) { return fs::path(name).stem().string(); }

// "1341847980.722988.png" -> 1341847980.722988; NaN when the stem is not one number.
double TimestampOf(const std::string& name) {
  const std::string s = Stem(name);
  double t = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), t);
  if (ec != std::errc() || p != s.data() + s.size()) return std::numeric_limits<double>::quiet_NaN();
  return t;
}

std::vector<ReferencePose> ReadColmapPoses(const fs::path& dir) {
  const Reconstruction model = ReadModel(dir);
  std::vector<ReferencePose> poses;
  for (const auto& [id, image] : model.images) {
    ReferencePose p;
    p.name = image.name;
    p.center = image.ProjectionCenter();
    p.R_cam_to_world = image.RotationWorldToCamera().transpose();
    poses.push_back(p);
  }
  return poses;
}

// Strecha's *.camera: K (3 rows), distortion (1 row), R (3 rows, camera axes as columns: the
// projection is K [R^T | -R^T C]), C (1 row), width height.
std::vector<ReferencePose> ReadStrechaPoses(const fs::path& dir) {
  std::vector<ReferencePose> poses;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".camera") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f);
    std::vector<double> v;
    double x;
    while (in >> x) v.push_back(x);
    if (v.size() < 3 * 3 + 3 + 9 + 3) ThrowBadInput(f.string(), "", "expected K, distortion, R, C in a Strecha .camera file");
    ReferencePose p;
    p.name = f.stem().string();  // "0000.jpg.camera" -> "0000.jpg"
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) p.R_cam_to_world(r, c) = v[static_cast<std::size_t>(12 + 3 * r + c)];
    p.center = Eigen::Vector3d(v[21], v[22], v[23]);
    poses.push_back(p);
  }
  return poses;
}

std::vector<ReferencePose> ReadTruthPoses(const fs::path& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFileToString(path));
  } catch (const nlohmann::json::exception& e) {
    ThrowBadInput(path.string(), "", std::string("not valid JSON: ") + e.what());
  }
  if (!j.contains("images") || !j["images"].is_array())
    ThrowBadInput(path.string(), "", "no \"images\" array (expected a metricsfm synthetic truth.json)");
  std::vector<ReferencePose> poses;
  try {
    for (const auto& im : j["images"]) {
      ReferencePose p;
      p.name = im.at("name").get<std::string>();
      p.timestamp = im.value("timestamp", std::numeric_limits<double>::quiet_NaN());
      const auto& c2w = im.at("camera_to_world");
      for (int r = 0; r < 3; ++r) {
        p.center[r] = c2w.at("translation").at(static_cast<std::size_t>(r)).get<double>();
        for (int c = 0; c < 3; ++c)
          p.R_cam_to_world(r, c) = c2w.at("rotation").at(static_cast<std::size_t>(r)).at(static_cast<std::size_t>(c)).get<double>();
      }
      poses.push_back(p);
    }
  } catch (const nlohmann::json::exception& e) {
    ThrowBadInput(path.string(), "images", std::string("bad pose: ") + e.what());
  }
  return poses;
}

std::vector<ReferencePose> ReadTumPoses(const fs::path& path) {
  std::ifstream in(path);
  if (!in) ThrowBadInput(path.string(), "", "cannot open for reading");
  std::vector<ReferencePose> poses;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream s(line);
    double v[8];
    for (double& x : v)
      if (!(s >> x)) ThrowBadInput(path.string(), "line " + std::to_string(line_no), "expected 'timestamp tx ty tz qx qy qz qw'");
    ReferencePose p;
    p.timestamp = v[0];
    p.center = Eigen::Vector3d(v[1], v[2], v[3]);
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 0.01) ThrowBadInput(path.string(), "line " + std::to_string(line_no), "quaternion is not unit length");
    p.R_cam_to_world = q.normalized().toRotationMatrix();
    poses.push_back(p);
  }
  std::sort(poses.begin(), poses.end(), [](const auto& a, const auto& b) { return a.timestamp < b.timestamp; });
  return poses;
}

}  // namespace

std::vector<ReferencePose> ReadReferencePoses(const fs::path& path) {
  if (!fs::exists(path)) ThrowBadInput(path.string(), "", "no such reference poses file or folder");
  std::vector<ReferencePose> poses;
  if (fs::is_directory(path)) {
    if (HasModel(path)) {
      poses = ReadColmapPoses(path);
    } else {
      bool strecha = false;
      for (const auto& e : fs::directory_iterator(path))
        if (e.path().extension() == ".camera") strecha = true;
      if (!strecha) ThrowBadInput(path.string(), "", "neither a COLMAP model nor a folder of Strecha .camera files");
      poses = ReadStrechaPoses(path);
    }
  } else if (path.extension() == ".json") {
    poses = ReadTruthPoses(path);
  } else {
    poses = ReadTumPoses(path);
  }
  if (poses.empty()) ThrowBadInput(path.string(), "", "no poses");
  return poses;
}

std::vector<PoseMatch> MatchPoses(const std::vector<std::pair<std::string, Eigen::Vector3d>>& model_centres,
                                  const std::vector<ReferencePose>& reference, double max_gap) {
  std::map<std::string, const ReferencePose*> by_name, by_file, by_stem;
  std::vector<const ReferencePose*> timed;
  for (const auto& p : reference) {
    if (!p.name.empty()) {
      by_name[p.name] = &p;
      by_file[FileName(p.name)] = &p;
      by_stem[Stem(p.name)] = &p;
    }
    // Named poses with a time too (a generated video's frames): a video's keyframes are named by time.
    if (std::isfinite(p.timestamp)) timed.push_back(&p);
  }
  std::stable_sort(timed.begin(), timed.end(), [](const ReferencePose* a, const ReferencePose* b) { return a->timestamp < b->timestamp; });
  std::vector<PoseMatch> matches;
  for (const auto& [name, centre] : model_centres) {
    const ReferencePose* ref = nullptr;
    if (auto it = by_name.find(name); it != by_name.end()) ref = it->second;
    else if (auto it2 = by_file.find(FileName(name)); it2 != by_file.end()) ref = it2->second;
    else if (auto it3 = by_stem.find(Stem(name)); it3 != by_stem.end()) ref = it3->second;
    if (ref) {
      matches.push_back({name, centre, ref->center, ref->R_cam_to_world});
      continue;
    }
    const double t = TimestampOf(name);
    if (!std::isfinite(t) || timed.empty()) continue;
    auto it = std::lower_bound(timed.begin(), timed.end(), t, [](const ReferencePose* p, double x) { return p->timestamp < x; });
    if (it == timed.end()) {
      if (t - timed.back()->timestamp <= max_gap) matches.push_back({name, centre, timed.back()->center, timed.back()->R_cam_to_world});
    } else if (it == timed.begin()) {
      if ((*it)->timestamp - t <= max_gap) matches.push_back({name, centre, (*it)->center, (*it)->R_cam_to_world});
    } else {
      const ReferencePose* a = *(it - 1);
      const ReferencePose* b = *it;
      if (b->timestamp - a->timestamp > 2 * max_gap) continue;  // a hole in the trajectory
      const double w = (t - a->timestamp) / std::max(1e-12, b->timestamp - a->timestamp);
      const Eigen::Quaterniond q = Eigen::Quaterniond(a->R_cam_to_world).slerp(w, Eigen::Quaterniond(b->R_cam_to_world));
      matches.push_back({name, centre, (1 - w) * a->center + w * b->center, q.toRotationMatrix()});
    }
  }
  return matches;
}

InitialAlignment ParseInitialAlignment(const std::string& name) {
  if (name == "auto") return InitialAlignment::kAuto;
  if (name == "poses") return InitialAlignment::kPoses;
  if (name == "transform") return InitialAlignment::kTransform;
  if (name == "features") return InitialAlignment::kFeatures;
  if (name == "identity") return InitialAlignment::kIdentity;
  throw Error(ErrorKind::kUsage, "unknown initial alignment '" + name + "' (auto, poses, transform, features, identity)");
}

double ParseUnitScale(const std::string& unit) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 0.01;
  if (unit == "mm") return 0.001;
  if (unit == "in") return 0.0254;
  if (unit == "ft") return 0.3048;
  double f = 0;
  auto [p, ec] = std::from_chars(unit.data(), unit.data() + unit.size(), f);
  if (ec != std::errc() || p != unit.data() + unit.size() || !(f > 0) || !std::isfinite(f))
    throw Error(ErrorKind::kUsage, "unknown reference unit '" + unit + "' (m, cm, mm, in, ft or metres per unit)");
  return f;
}

Eigen::Matrix4d ReadRigidTransform(const fs::path& path) {
  const std::string text = ReadFileToString(path);
  std::vector<double> v;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') {
    try {
      const auto j = nlohmann::json::parse(text);
      for (const auto& row : j.at("matrix"))
        for (const auto& x : row) v.push_back(x.get<double>());
    } catch (const nlohmann::json::exception& e) {
      ThrowBadInput(path.string(), "", std::string("expected JSON with a 4x4 \"matrix\": ") + e.what());
    }
  } else {
    std::istringstream in(text);
    double x;
    while (in >> x) v.push_back(x);
    if (!in.eof()) ThrowBadInput(path.string(), "", "expected 16 numbers (a row-major 4x4 matrix)");
  }
  if (v.size() != 16) ThrowBadInput(path.string(), "", "expected a 4x4 matrix, found " + std::to_string(v.size()) + " numbers");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = v[static_cast<std::size_t>(4 * r + c)];
  const Eigen::Matrix3d A = M.block<3, 3>(0, 0);
  const double s = std::cbrt(A.determinant());
  if (!M.allFinite() || std::abs(s - 1) > 1e-3 || (A.transpose() * A - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
      M.row(3).head<3>().norm() > 1e-9 || std::abs(M(3, 3) - 1) > 1e-9)
    ThrowBadInput(path.string(), "", "not a rigid motion (scale " + std::to_string(s) + "): evaluate never rescales the model");
  return M;
}

OrientationFit FitOrientations(const std::vector<Eigen::Matrix3d>& model_world_to_cam,
                               const std::vector<Eigen::Matrix3d>& reference_cam_to_world) {
  if (model_world_to_cam.empty() || model_world_to_cam.size() != reference_cam_to_world.size())
    throw Error(ErrorKind::kInternal, "FitOrientations needs pairs of rotations");
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < model_world_to_cam.size(); ++i) sum += reference_cam_to_world[i] * model_world_to_cam[i];
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  OrientationFit fit;
  fit.model_to_reference = svd.matrixU() * D * svd.matrixV().transpose();
  double sq = 0;
  for (std::size_t i = 0; i < model_world_to_cam.size(); ++i) {
    const Eigen::AngleAxisd e(fit.model_to_reference.transpose() * reference_cam_to_world[i] * model_world_to_cam[i]);
    sq += e.angle() * e.angle();
  }
  fit.rms_deg = std::sqrt(sq / static_cast<double>(model_world_to_cam.size())) * 180.0 / M_PI;
  return fit;
}

}  // namespace metricsfm
