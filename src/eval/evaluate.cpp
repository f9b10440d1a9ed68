// Evaluate(): reads the model and the references, registers rigidly, scores, writes eval.json,
// distances.ply and report.html. The order of the figures follows docs/evaluation.md.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "eval_internal.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/eval.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/report.hpp"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace metricsfm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Fmt(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

ordered_json JsonNumber(double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(nullptr); }

ordered_json MatrixJson(const Eigen::Matrix4d& M) {
  ordered_json rows = ordered_json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return rows;
}

ordered_json StatsJson(const DistanceStats& s) {
  return {{"count", s.count}, {"mean", s.mean}, {"median", s.median}, {"rms", s.rms}, {"p95", s.p95}, {"max", s.max}};
}

ordered_json ReadJsonIfExists(const fs::path& p, std::vector<std::string>& warnings) {
  if (!fs::exists(p)) return nullptr;
  try {
    return ordered_json::parse(ReadFileToString(p));
  } catch (const std::exception& e) {
    warnings.push_back(p.string() + ": not readable JSON, ignored");
    return nullptr;
  }
}

std::vector<Eigen::Vector3f> Transformed(const std::vector<Eigen::Vector3f>& pts, const Eigen::Matrix4d& T) {
  const Eigen::Matrix3f A = T.block<3, 3>(0, 0).cast<float>();
  const Eigen::Vector3f b = T.block<3, 1>(0, 3).cast<float>();
  std::vector<Eigen::Vector3f> out(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) out[i] = A * pts[i] + b;
  return out;
}

// Height of the floor along `up`: the lowest well-populated 1 cm level of the cloud (a floor is
// the largest horizontal surface in a room; a level with >= 30 % of the busiest level's points
// in the lowest 40 % of the height range), refined as the mean of the points within 3 cm.
double FloorLevel(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3d& up) {
  if (pts.empty()) return kNaN;
  std::vector<double> h(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) h[i] = up.dot(pts[i].cast<double>());
  std::vector<double> sorted = h;
  std::sort(sorted.begin(), sorted.end());
  const double lo = sorted[sorted.size() / 1000], hi = sorted[sorted.size() - 1 - sorted.size() / 1000];
  if (!(hi > lo)) return lo;
  const double bin = 0.01;
  const auto nbins = static_cast<std::size_t>(std::min(100000.0, std::ceil((hi - lo) / bin)) + 1);
  std::vector<std::size_t> counts(nbins, 0);
  for (double x : h)
    if (x >= lo && x <= hi) ++counts[std::min(nbins - 1, static_cast<std::size_t>((x - lo) / bin))];
  const std::size_t busiest = *std::max_element(counts.begin(), counts.end());
  std::size_t pick = 0;
  for (std::size_t i = 0; i < nbins; ++i)
    if (counts[i] >= 0.3 * static_cast<double>(busiest) && static_cast<double>(i) * bin < 0.4 * (hi - lo)) {
      pick = i;
      break;
    } else if (static_cast<double>(i) * bin >= 0.4 * (hi - lo)) {
      pick = static_cast<std::size_t>(std::max_element(counts.begin(), counts.begin() + static_cast<std::ptrdiff_t>(i)) - counts.begin());
      break;
    }
  const double level = lo + (static_cast<double>(pick) + 0.5) * bin;
  double sum = 0;
  std::size_t n = 0;
  for (double x : h)
    if (std::abs(x - level) < 0.03) {
      sum += x;
      ++n;
    }
  return n ? sum / static_cast<double>(n) : level;
}

std::vector<double> Histogram(const std::vector<float>& d, double bin, double max) {
  std::vector<double> counts(static_cast<std::size_t>(std::round(max / bin)), 0.0);
  for (float x : d)
    if (x < max) counts[std::min(counts.size() - 1, static_cast<std::size_t>(x / bin))] += 1;
  return counts;
}

// Share of values at or below each of steps*k, k = 1..n.
std::vector<double> Cumulative(std::vector<float> d, double step, std::size_t n) {
  std::sort(d.begin(), d.end());
  std::vector<double> out;
  for (std::size_t k = 1; k <= n; ++k) {
    const auto it = std::upper_bound(d.begin(), d.end(), static_cast<float>(step * static_cast<double>(k)));
    out.push_back(d.empty() ? 0.0 : static_cast<double>(it - d.begin()) / static_cast<double>(d.size()));
  }
  return out;
}

struct ModelInput;
fs::path OutDir(const EvalOptions& o, const ModelInput& m);

struct ModelInput {
  fs::path cloud_path, model_dir, metric_dir;
  PointCloud cloud;
  std::vector<std::pair<std::string, Eigen::Vector3d>> centres;
  std::map<std::string, Eigen::Matrix3d> world_to_cam;  // by image name
};

ModelInput LoadModel(const EvalOptions& o) {
  ModelInput m;
  if (!o.workspace.empty()) m.metric_dir = o.workspace / "metric";
  m.model_dir = o.model_dir;
  if (m.model_dir.empty() && !m.metric_dir.empty() && HasModel(m.metric_dir)) m.model_dir = m.metric_dir;
  if (!o.model_dir.empty() && !HasModel(o.model_dir))
    ThrowBadInput(o.model_dir.string(), "", "no COLMAP model here (cameras, images, points3D as .bin or .txt)");
  m.cloud_path = o.cloud;
  if (m.cloud_path.empty() && o.model_dir.empty() && !m.metric_dir.empty() && fs::exists(m.metric_dir / "fused.ply"))
    m.cloud_path = m.metric_dir / "fused.ply";
  if (m.cloud_path.empty() && m.model_dir.empty())
    ThrowBadInput(m.metric_dir.empty() ? std::string("(no model)") : m.metric_dir.string(), "",
                  "no metric model to evaluate: neither fused.ply nor a COLMAP model (run 'metricsfm scale' first, or give --model/--cloud)");
  if (!m.model_dir.empty()) {
    const Reconstruction rec = ReadModel(m.model_dir);
    for (const auto& [id, im] : rec.images) {
      m.centres.emplace_back(im.name, im.ProjectionCenter());
      m.world_to_cam[im.name] = im.RotationWorldToCamera();
    }
    if (m.cloud_path.empty()) {
      for (const auto& [id, p] : rec.points3D) {
        m.cloud.positions.push_back(p.xyz.cast<float>());
        m.cloud.colors.push_back(p.rgb);
      }
    }
  }
  if (!m.cloud_path.empty()) m.cloud = ReadReferenceCloud(m.cloud_path);
  return m;
}

fs::path OutDir(const EvalOptions& o, const ModelInput& m) {
  if (!o.out.empty()) return o.out;
  if (!o.workspace.empty()) return o.workspace / "eval";
  const fs::path base = !m.cloud_path.empty() ? m.cloud_path : m.model_dir;
  return base.parent_path() / (base.filename().string() + "_eval");
}

// Refuses references whose size says they are not in metres, unless the unit was given.
double ReferenceUnitScale(const EvalOptions& o, const PointCloud& model, const PointCloud& reference, const fs::path& model_name) {
  if (o.reference_unit_scale > 0) return o.reference_unit_scale;
  if (model.size() < 10 || reference.size() < 10) return 1.0;
  const double dm = RobustDiagonal(model.positions), dr = RobustDiagonal(reference.positions);
  if (!(dm > 0) || !(dr > 0)) return 1.0;
  const double ratio = dr / dm;
  const std::string sizes = Fmt("its extent is %.4g units against the model's %.3g m (%.0fx)", dr, dm, ratio);
  if (ratio > 300 && ratio < 3000)
    ThrowBadInput(o.reference.string(), "", "looks like millimetres: " + sizes + "; convert it to metres or give its unit (--reference-unit 0.001)");
  if (ratio > 30 && ratio <= 300)
    ThrowBadInput(o.reference.string(), "", "looks like centimetres: " + sizes + "; convert it to metres or give its unit (--reference-unit 0.01)");
  if (ratio >= 3000 || ratio > 30)
    ThrowBadInput(o.reference.string(), "", "is not in the model's units: " + sizes);
  if (ratio < 1.0 / 30)
    ThrowBadInput(model_name.string(), "", Fmt("is %.0fx larger than the reference (%.3g against %.3g units): is the model metric?", 1 / ratio, dm, dr));
  return 1.0;
}

// Furniture tops: the model's evidence (transform.json + aligned/segments.json) against the same
// surfaces in the reference, found around the mapped segment centroid.
std::vector<HeightComparison> CompareHeights(const ordered_json& transform, const ordered_json& segments,
                                             const PointCloud& model, const PointCloud* reference,
                                             const Eigen::Matrix4d& S, double ref_floor, const Eigen::Vector3d& up) {
  std::vector<HeightComparison> out;
  if (!transform.is_object() || !transform.contains("evidence")) return out;
  const double scale = transform.value("scale", 1.0);
  std::map<int, Eigen::Vector3d> centroids;
  if (segments.is_object() && segments.contains("segments"))
    for (const auto& s : segments["segments"]) {
      if (!s.contains("id") || !s.contains("centroid") || s["centroid"].size() != 3) continue;
      centroids[s["id"].get<int>()] = Eigen::Vector3d(s["centroid"][0].get<double>(), s["centroid"][1].get<double>(),
                                                       s["centroid"][2].get<double>());
    }
  for (const auto& e : transform["evidence"]) {
    HeightComparison h;
    h.segment = e.value("segment", -1);
    h.cls = e.value("class", std::string());
    h.model_m = e.value("height_m", kNaN);
    if (h.cls.empty() || h.cls == "background" || e.value("weight", 0.0) <= 0) continue;
    const auto it = centroids.find(h.segment);
    if (reference && it != centroids.end() && std::isfinite(ref_floor) && std::isfinite(h.model_m)) {
      // Snap the segment's centre onto the model's points at the claimed height.
      Eigen::Vector3d c = scale * it->second;
      c.z() = h.model_m;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (const auto& p : model.positions)
        if ((p.head<2>().cast<double>() - c.head<2>()).norm() < 0.3 && std::abs(p.z() - c.z()) < 0.03) {
          sum += p.cast<double>();
          ++n;
        }
      if (n >= 5) c = sum / n;
      const Eigen::Vector3d q = S.block<3, 3>(0, 0) * c + S.block<3, 1>(0, 3);
      const double hq = up.dot(q);
      std::vector<double> hs;
      for (std::size_t i = 0; i < reference->size(); ++i) {
        const Eigen::Vector3d p = reference->positions[i].cast<double>();
        const double hp = up.dot(p);
        if (std::abs(hp - hq) > 0.15) continue;
        if (((p - hp * up) - (q - hq * up)).norm() > 0.2) continue;
        if (reference->has_normals() && std::abs(up.dot(reference->normals[i].cast<double>())) < 0.9) continue;
        hs.push_back(hp);
      }
      if (hs.size() >= 5) {
        std::nth_element(hs.begin(), hs.begin() + static_cast<std::ptrdiff_t>(hs.size() / 2), hs.end());
        h.reference_m = hs[hs.size() / 2] - ref_floor;
      }
    }
    out.push_back(h);
  }
  return out;
}

ordered_json HeightHistogram(const PointCloud& model, const ordered_json& transform) {
  const double bin = 0.02, max = 3.0;
  std::vector<double> counts(static_cast<std::size_t>(max / bin), 0.0);
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (model.has_normals() && std::abs(model.normals[i].z()) < 0.9) continue;
    const double z = model.positions[i].z();
    if (z >= 0 && z < max) counts[static_cast<std::size_t>(z / bin)] += 1;
  }
  ordered_json classes = ordered_json::array();
  if (transform.is_object() && transform.contains("evidence"))
    for (const auto& e : transform["evidence"])
      if (e.value("weight", 0.0) > 0)
        classes.push_back({{"class", e.value("class", "")}, {"height_m", e.value("height_m", 0.0)},
                           {"prior_mean_m", e.value("prior_mean_m", 0.0)}});
  return {{"bin_m", bin}, {"counts", counts}, {"classes", classes}};
}

}  // namespace

EvalResult Evaluate(const EvalOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (o.reference.empty() && o.reference_poses.empty())
    throw Error(ErrorKind::kUsage, "evaluate needs a reference: --reference SCAN and/or --reference-poses FILE");
  if (o.workspace.empty() && o.model_dir.empty() && o.cloud.empty())
    throw Error(ErrorKind::kUsage, "evaluate needs a model: --workspace DIR, --model DIR or --cloud FILE");
  if (o.initial == InitialAlignment::kTransform && !o.initial_transform)
    throw Error(ErrorKind::kUsage, "initial alignment 'transform' needs the transform");
  Progress progress("evaluate", 6);
  EvalResult res;
  auto lap = start;
  auto time_step = [&](const char* name) {
    const auto now = std::chrono::steady_clock::now();
    res.step_seconds.emplace_back(name, std::chrono::duration<double>(now - lap).count());
    lap = now;
  };

  ModelInput m = LoadModel(o);
  time_step("load_model");
  const fs::path model_name = !m.cloud_path.empty() ? m.cloud_path : m.model_dir;
  if (m.cloud.empty() && m.centres.empty()) ThrowBadInput(model_name.string(), "", "the model has no points and no cameras");
  progress.Advance();

  PointCloud reference;
  const bool have_ref = !o.reference.empty();
  if (have_ref) {
    reference = ReadReferenceCloud(o.reference);
    res.reference_unit_scale = m.cloud.empty() ? (o.reference_unit_scale > 0 ? o.reference_unit_scale : 1.0)
                                               : ReferenceUnitScale(o, m.cloud, reference, model_name);
    if (res.reference_unit_scale != 1.0) {
      for (auto& p : reference.positions) p *= static_cast<float>(res.reference_unit_scale);
      res.warnings.push_back(Fmt("reference coordinates multiplied by %g to metres", res.reference_unit_scale));
    }
  }
  time_step("load_reference");
  if (have_ref && m.cloud.empty()) ThrowBadInput(model_name.string(), "", "the model has no points to compare with the reference scan");
  progress.Advance();

  // Reference poses: the similarity of the camera centres measures the scale error.
  Similarity pose_rigid;
  bool have_pose_fit = false;
  if (!o.reference_poses.empty()) {
    const auto poses = ReadReferencePoses(o.reference_poses);
    if (m.centres.empty())
      ThrowBadInput(model_name.string(), "", "reference poses were given but the model has no cameras (give --model or a workspace)");
    const auto matches = MatchPoses(m.centres, poses, o.max_timestamp_gap_s);
    res.matched_poses = matches.size();
    if (matches.size() < 3) {
      const std::string msg = "only " + std::to_string(matches.size()) + " of the model's " + std::to_string(m.centres.size()) +
                              " images match a reference pose (by name, file stem or timestamp); 3 are needed";
      if (o.initial == InitialAlignment::kPoses || !have_ref) ThrowBadInput(o.reference_poses.string(), "", msg);
      res.warnings.push_back(o.reference_poses.string() + ": " + msg);
    } else {
      std::vector<Eigen::Vector3d> a, b;
      for (const auto& mt : matches) {
        a.push_back(mt.model);
        b.push_back(mt.reference);
      }
      const Similarity sim = FitSimilarity(a, b, true);
      pose_rigid = FitSimilarity(a, b, false);
      have_pose_fit = true;
      res.pose_scale_error_pct = (1.0 / sim.scale - 1.0) * 100.0;
      res.similarity_model_to_reference = sim.Matrix();
      double sum = 0;
      for (std::size_t i = 0; i < a.size(); ++i) sum += (sim.Apply(a[i]) - b[i]).squaredNorm();
      res.pose_rms_m = std::sqrt(sum / static_cast<double>(a.size()));
      res.scale_error_pct = res.pose_scale_error_pct;
      res.scale_error_source = "poses";
      res.model_to_reference = pose_rigid.Matrix();
      res.alignment = "poses";
      std::vector<Eigen::Matrix3d> model_r, reference_r;
      for (const auto& mt : matches) {
        model_r.push_back(m.world_to_cam.at(mt.name));
        reference_r.push_back(mt.reference_R_cam_to_world);
      }
      const OrientationFit of = FitOrientations(model_r, reference_r);
      res.gravity_error_orientations_deg =
          std::acos(std::clamp(o.reference_up.normalized().dot(of.model_to_reference * Eigen::Vector3d::UnitZ()), -1.0, 1.0)) * 180.0 / M_PI;
      res.orientation_rms_deg = of.rms_deg;
    }
  }
  progress.Advance();

  // Initial rigid alignment, then rigid point-to-plane ICP.
  InitialAlignment init = o.initial;
  if (init == InitialAlignment::kAuto) init = have_pose_fit ? InitialAlignment::kPoses : InitialAlignment::kFeatures;
  if (init == InitialAlignment::kPoses && !have_pose_fit)
    throw Error(ErrorKind::kUsage, "initial alignment 'poses' needs --reference-poses matching the model's images");
  PointCloud model_ds, ref_ds;
  double voxel = 0;
  Eigen::Matrix4d cloud_similarity = Eigen::Matrix4d::Identity();
  if (have_ref) {
    const double diag = RobustDiagonal(reference.positions);
    voxel = o.icp_voxel_m > 0 ? o.icp_voxel_m : std::max(0.01, diag / 300);
    if (init == InitialAlignment::kTransform) {
      res.model_to_reference = *o.initial_transform;
      res.alignment = "transform";
    } else if (init == InitialAlignment::kIdentity) {
      res.model_to_reference = Eigen::Matrix4d::Identity();
      res.alignment = "identity";
    } else if (init == InitialAlignment::kFeatures) {
      res.model_to_reference = AlignByFeatures(m.cloud, reference, std::max(0.05, diag / 100), o.threads);
      res.alignment = "features";
    }
    time_step("initial_alignment");
    model_ds = Downsample(m.cloud, voxel);
    // ICP needs no more than a few ten thousand model points spread evenly.
    if (model_ds.size() > 30000) {
      const std::size_t stride = (model_ds.size() + 29999) / 30000;
      std::vector<Eigen::Vector3f> kept;
      for (std::size_t i = 0; i < model_ds.size(); i += stride) kept.push_back(model_ds.positions[i]);
      model_ds.positions = std::move(kept);
      model_ds.normals.clear();
      model_ds.colors.clear();
    }
    ref_ds = Downsample(reference, voxel);
    ref_ds.normals.clear();
    EstimateNormals(ref_ds, 3 * voxel, o.threads);
    IcpOptions icp;
    icp.radii_m = {20 * voxel, 10 * voxel, 5 * voxel, 2.5 * voxel};
    icp.threads = o.threads;
    const IcpResult rigid = RefineIcp(model_ds.positions, ref_ds, res.model_to_reference, icp);
    time_step("rigid_icp");
    res.model_to_reference = rigid.transform;
    res.icp_rms_m = rigid.rms;
    // Overlap: the share of model points near the reference once registered.
    const auto near = NearestDistances(Transformed(model_ds.positions, rigid.transform), ref_ds.positions, o.threads);
    const double near_radius = std::max(10 * voxel, 0.1);
    const auto close = static_cast<double>(std::count_if(near.begin(), near.end(), [&](float d) { return d < near_radius; }));
    const double overlap = close / static_cast<double>(std::max<std::size_t>(1, near.size()));
    if (overlap < 0.1)
      ThrowBadInput(o.reference.string(), "",
                    Fmt("does not overlap the model: after registration only %.1f %% of the model lies within %.2f m of it", 100 * overlap, near_radius));
    if (overlap < 0.5) res.warnings.push_back(Fmt("only %.0f %% of the model lies within %.2f m of the reference", 100 * overlap, near_radius));
    // The scale the cloud would need: a separate 7-DoF ICP from the rigid result; never applied
    // to the scored model.
    IcpOptions sim = icp;
    sim.estimate_scale = true;
    sim.radii_m = {10 * voxel, 5 * voxel, 2.5 * voxel};
    sim.iterations_per_radius = 20;
    const IcpResult scaled = RefineIcp(model_ds.positions, ref_ds, rigid.transform, sim);
    res.cloud_scale_error_pct = (1.0 / scaled.scale - 1.0) * 100.0;
    cloud_similarity = scaled.transform;
    time_step("scale_icp");
    res.cloud_similarity_model_to_reference = scaled.transform;
    if (!have_pose_fit) {
      res.scale_error_pct = res.cloud_scale_error_pct;
      res.scale_error_source = "cloud";
      res.similarity_model_to_reference = scaled.transform;
    }
  } else if (init == InitialAlignment::kTransform) {
    res.model_to_reference = *o.initial_transform;
    res.alignment = "transform";
  }
  progress.Advance();

  // Gravity through the scale-corrected registration when there are clouds (a rigid fit of a
  // mis-scaled room tilts a little to share out the error), else the rigid pose fit.
  const Eigen::Vector3d up = o.reference_up.normalized();
  const Eigen::Matrix3d R = res.model_to_reference.block<3, 3>(0, 0);
  const Eigen::Matrix3d Rg = have_ref ? Eigen::Matrix3d(cloud_similarity.block<3, 3>(0, 0) / cloud_similarity.block<3, 3>(0, 0).col(0).norm()) : R;
  res.gravity_error_deg = std::acos(std::clamp(up.dot(Rg * Eigen::Vector3d::UnitZ()), -1.0, 1.0)) * 180.0 / M_PI;

  ordered_json hist = ordered_json::object(), curves = ordered_json::object();
  std::vector<float> d_mr;
  ordered_json transform_json = nullptr, segments_json = nullptr, report_json = nullptr;
  if (!m.metric_dir.empty()) {
    transform_json = ReadJsonIfExists(m.metric_dir / "transform.json", res.warnings);
    segments_json = ReadJsonIfExists(o.workspace / "aligned" / "segments.json", res.warnings);
    report_json = ReadJsonIfExists(o.workspace / "report.json", res.warnings);
  }
  // Floor and furniture heights are compared through the scale-corrected registration.
  const Eigen::Matrix4d S = have_ref ? cloud_similarity : res.similarity_model_to_reference;
  if (have_ref) {
    res.has_cloud = true;
    const auto model_in_ref = Transformed(m.cloud.positions, res.model_to_reference);
    d_mr = NearestDistances(model_in_ref, reference.positions, o.threads);
    const auto d_rm = NearestDistances(reference.positions, model_in_ref, o.threads);
    time_step("distances");
    for (double t : o.thresholds_m) {
      ThresholdScore s;
      s.threshold_m = t;
      s.accuracy = static_cast<double>(std::count_if(d_mr.begin(), d_mr.end(), [&](float d) { return d <= t; })) / static_cast<double>(d_mr.size());
      s.completeness = static_cast<double>(std::count_if(d_rm.begin(), d_rm.end(), [&](float d) { return d <= t; })) / static_cast<double>(d_rm.size());
      s.f1 = s.accuracy + s.completeness > 0 ? 2 * s.accuracy * s.completeness / (s.accuracy + s.completeness) : 0;
      res.scores.push_back(s);
    }
    hist = {{"bin_m", 0.01}, {"max_m", 0.5}, {"model_to_reference", Histogram(d_mr, 0.01, 0.5)},
            {"reference_to_model", Histogram(d_rm, 0.01, 0.5)}};
    curves = {{"step_m", 0.005}, {"accuracy", Cumulative(d_mr, 0.005, 100)}, {"completeness", Cumulative(d_rm, 0.005, 100)}};
    res.dist_model_to_reference = Summarize(d_mr);
    res.dist_reference_to_model = Summarize(d_rm);
    // Floor: the reference floor's height above the model's z = 0, in metres, through the
    // scale-corrected similarity (so that the scale error does not show up as a floor offset).
    const double ref_floor = FloorLevel(reference.positions, up);
    if (std::isfinite(ref_floor)) {
      const double s = S.block<3, 3>(0, 0).col(0).norm();
      const Eigen::Matrix3d Rs = S.block<3, 3>(0, 0) / s;
      std::vector<double> z;
      for (const auto& p : reference.positions) {
        if (std::abs(up.dot(p.cast<double>()) - ref_floor) > 0.03) continue;
        const Eigen::Vector3d pm = Rs.transpose() * (p.cast<double>() - S.block<3, 1>(0, 3)) / s;
        z.push_back(pm.z() * s);
      }
      if (!z.empty()) {
        std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
        res.floor_offset_m = z[z.size() / 2];
      }
    }
    res.heights = CompareHeights(transform_json, segments_json, m.cloud, &reference, S, ref_floor, up);
    // distances.ply: the model as scored (in the reference frame) with its distance per point.
    PointCloud scored = m.cloud;
    scored.positions = model_in_ref;
    if (scored.has_normals()) {
      const Eigen::Matrix3f Rf = R.cast<float>();
      for (auto& n : scored.normals) n = Rf * n;
    }
    auto& field = scored.AddField("distance", PlyType::kFloat32);
    field.values.assign(d_mr.begin(), d_mr.end());
    fs::create_directories(OutDir(o, m));
    WritePly(scored, OutDir(o, m) / "distances.ply");
  } else {
    res.heights = CompareHeights(transform_json, segments_json, m.cloud, nullptr, S, kNaN, up);
  }
  progress.Advance();

  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const fs::path out = OutDir(o, m);
  fs::create_directories(out);
  res.out_dir = out;
  ordered_json j;
  j["format"] = "metricsfm-eval";
  j["version"] = 1;
  j["model"] = {{"cloud", m.cloud_path.string()}, {"colmap_model", m.model_dir.string()}, {"points", m.cloud.size()},
                {"images", m.centres.size()}};
  j["reference"] = {{"scan", o.reference.string()}, {"poses", o.reference_poses.string()}, {"points", reference.size()},
                    {"unit_scale", res.reference_unit_scale}};
  j["alignment"] = res.alignment;
  j["scale_error_pct"] = JsonNumber(res.scale_error_pct);
  j["scale_error_source"] = res.scale_error_source;
  j["pose_scale_error_pct"] = JsonNumber(res.pose_scale_error_pct);
  j["cloud_scale_error_pct"] = JsonNumber(res.cloud_scale_error_pct);
  j["matched_poses"] = res.matched_poses;
  j["pose_rms_m"] = JsonNumber(res.pose_rms_m);
  j["gravity_error_deg"] = JsonNumber(res.gravity_error_deg);
  j["gravity_error_orientations_deg"] = JsonNumber(res.gravity_error_orientations_deg);
  j["orientation_rms_deg"] = JsonNumber(res.orientation_rms_deg);
  j["floor_offset_m"] = JsonNumber(res.floor_offset_m);
  j["icp_rms_m"] = JsonNumber(res.icp_rms_m);
  j["model_to_reference"] = MatrixJson(res.model_to_reference);
  j["similarity_model_to_reference"] = MatrixJson(res.similarity_model_to_reference);
  if (res.has_cloud) j["cloud_similarity_model_to_reference"] = MatrixJson(res.cloud_similarity_model_to_reference);
  if (res.has_cloud) {
    j["distances"] = {{"model_to_reference", StatsJson(res.dist_model_to_reference)},
                      {"reference_to_model", StatsJson(res.dist_reference_to_model)}};
    ordered_json scores = ordered_json::array();
    for (const auto& s : res.scores)
      scores.push_back({{"threshold_m", s.threshold_m}, {"accuracy", s.accuracy}, {"completeness", s.completeness}, {"f1", s.f1}});
    j["scores"] = scores;
    j["distance_histograms"] = hist;
    j["cumulative"] = curves;
  }
  ordered_json heights = ordered_json::array();
  for (const auto& h : res.heights)
    heights.push_back({{"segment", h.segment}, {"class", h.cls}, {"model_m", JsonNumber(h.model_m)}, {"reference_m", JsonNumber(h.reference_m)},
                       {"difference_m", JsonNumber(h.model_m - h.reference_m)}});
  j["heights"] = heights;
  j["height_histogram"] = HeightHistogram(m.cloud, transform_json);
  if (transform_json.is_object()) {
    ordered_json t;
    for (const char* k : {"scale", "scale_sigma", "scale_interval95", "status", "region"})
      if (transform_json.contains(k)) t[k] = transform_json[k];
    j["metric_transform"] = t;
  }
  if (report_json.is_object() && report_json.contains("stages")) j["stages"] = report_json["stages"];
  j["warnings"] = res.warnings;
  ordered_json steps = ordered_json::object();
  for (const auto& [k, v] : res.step_seconds) steps[k] = v;
  j["step_seconds"] = steps;
  j["seconds"] = res.seconds;
  WriteFileAtomically(out / "eval.json", [&](std::ofstream& f) { f << j.dump(1) << "\n"; }, false);
  if (o.write_report) WriteEvalReport(out / "eval.json", out / "report.html");
  progress.Advance();
  progress.Finish();
  return res;
}

}  // namespace metricsfm
