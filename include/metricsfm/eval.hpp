// Evaluation of a metric model against a laser scan and/or reference camera poses.
//
// The model is never rescaled before it is scored: it is registered to the reference by a
// rigid motion only (from reference poses, a given transform, or FPFH + RANSAC), refined by
// rigid point-to-plane ICP at shrinking radii, and its distances are measured as they are. The
// scale error is its own figure: the scale a similarity fit of the camera centres would add
// (with reference poses), or the scale a separate similarity ICP started from the rigid result
// finds (cloud only); see docs/evaluation.md.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "metricsfm/geometry/registration.hpp"
#include "metricsfm/options.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/similarity.hpp"

namespace metricsfm {

class Progress;

// ---------------------------------------------------------------------------------------------
// Top-level entry: `metricsfm evaluate`.

enum class InitialAlignment {
  kAuto,       // poses when reference poses match the model's images, else features
  kPoses,      // rigid fit of the model's camera centres to the reference poses
  kTransform,  // EvalOptions::initial_transform
  kFeatures,   // FPFH + RANSAC (rigid)
  kIdentity,   // the model is already in the reference frame
};

struct EvalOptions {
  std::filesystem::path model_dir;        // a COLMAP model in metres, or
  std::filesystem::path cloud;            // a point cloud in metres (a workspace's: the pipeline's RunEvaluate)
  std::filesystem::path reference;        // the reference scan (PLY, PCD, XYZ/TXT, PTS, PTX, LAS)
  std::filesystem::path reference_poses;  // COLMAP model folder, TUM trajectory, truth.json, Strecha gt folder
  std::filesystem::path out;              // default WS/eval (or beside --cloud/--model: <it>_eval)
  InitialAlignment initial = InitialAlignment::kAuto;
  std::optional<Eigen::Matrix4d> initial_transform;  // model -> reference, rigid (kTransform)
  // Reference units: 0 detects them (a reference about 1000x the model's size is refused as
  // millimetres, 100x as centimetres); otherwise the factor that turns reference units into metres.
  double reference_unit_scale = 0;
  Eigen::Vector3d reference_up = Eigen::Vector3d::UnitZ();  // gravity up in the reference frame
  double max_timestamp_gap_s = 0.1;  // TUM: largest distance to a trajectory sample when matching
  std::vector<double> thresholds_m = {0.01, 0.02, 0.05, 0.10, 0.20, 0.50};
  double icp_voxel_m = 0;  // 0: chosen from the scene size (about 1/300 of its diagonal, >= 1 cm)
  bool write_report = true;  // report.html beside eval.json
  int threads = 0;           // 0: all cores
  // The model's image names that differ from the names the reference poses use: a workspace's
  // safe names -> the user's (the pipeline's RunEvaluate fills it from WS/ingest.json).
  std::map<std::string, std::string> image_names;

  void Check() const;        // kUsage naming the flag (--reference-unit, --reference-up, ...)
};

struct DistanceStats {
  std::size_t count = 0;
  double mean = 0, median = 0, rms = 0, p95 = 0, max = 0;
};

// ETH3D convention: accuracy = share of model points within the threshold of the reference,
// completeness = share of reference points within the threshold of the model, F1 their
// harmonic mean.
struct ThresholdScore {
  double threshold_m = 0;
  double accuracy = 0, completeness = 0, f1 = 0;
};

struct HeightComparison {
  int segment = -1;
  std::string cls;
  double model_m = 0;  // height above the floor in the metric model
  double reference_m = std::numeric_limits<double>::quiet_NaN();  // same surface in the reference
};

// The distributions eval.json holds for the plots of report.html.
struct EvalPlots {
  // Distances (clouds only): counts per distance_bin_m up to distance_max_m, and the share within
  // k * cumulative_step_m for k = 1..cumulative_steps (accuracy: of the model's points to the
  // reference; completeness: of the reference's points to the model).
  double distance_bin_m = 0.01, distance_max_m = 0.5;
  std::vector<double> histogram_model_to_reference, histogram_reference_to_model;
  double cumulative_step_m = 0.005;
  std::size_t cumulative_steps = 100;
  std::vector<double> cumulative_accuracy, cumulative_completeness;
  // Heights: the model's upward-facing points per height_bin_m from 0 to height_max_m, and the
  // furniture classes the scale estimate used (its evidence of weight > 0).
  double height_bin_m = 0.02, height_max_m = 3.0;
  std::vector<double> height_counts;
  struct Class {
    std::string cls;
    double height_m = 0, prior_mean_m = 0;
  };
  std::vector<Class> height_classes;
};

struct EvalResult {
  std::string alignment;          // "poses", "transform", "features", "identity"
  Eigen::Matrix4d model_to_reference = Eigen::Matrix4d::Identity();  // rigid, the scored registration
  // Scale error: (model length / true length - 1) * 100. NaN when it could not be measured.
  double scale_error_pct = std::numeric_limits<double>::quiet_NaN();
  std::string scale_error_source;  // "poses" or "cloud"
  double pose_scale_error_pct = std::numeric_limits<double>::quiet_NaN();
  double cloud_scale_error_pct = std::numeric_limits<double>::quiet_NaN();
  // The similarity behind scale_error_pct (poses' when they decide, else the clouds').
  Eigen::Matrix4d similarity_model_to_reference = Eigen::Matrix4d::Identity();
  // The 7-DoF point-to-plane ICP from the rigid result (clouds only): the best motion estimate.
  Eigen::Matrix4d cloud_similarity_model_to_reference = Eigen::Matrix4d::Identity();
  std::size_t matched_poses = 0;
  double pose_rms_m = std::numeric_limits<double>::quiet_NaN();  // camera centres after the similarity
  double gravity_error_deg = std::numeric_limits<double>::quiet_NaN();
  // Gravity from the matched cameras' orientations alone (the rotation mean of reference x
  // model^T): free of the tilt a camera path at one height leaves to a centre fit, and of the
  // pull of the cloud's own planes on an ICP registration. Its spread says how well the
  // orientations agree (hand-eye offsets, drift).
  double gravity_error_orientations_deg = std::numeric_limits<double>::quiet_NaN();
  double orientation_rms_deg = std::numeric_limits<double>::quiet_NaN();
  double floor_offset_m = std::numeric_limits<double>::quiet_NaN();  // true floor height in the model frame
  double reference_unit_scale = 1;
  bool has_cloud = false;  // distances were measured
  DistanceStats dist_model_to_reference;  // accuracy side: each model point to the reference
  DistanceStats dist_reference_to_model;  // completeness side
  std::vector<ThresholdScore> scores;
  std::vector<HeightComparison> heights;
  std::vector<std::string> warnings;
  double icp_rms_m = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<std::string, double>> step_seconds;  // load_model, initial_alignment, ... (wall time)
  double seconds = 0;  // wall time: Evaluate's with loading, EvaluateInputs' its own
  EvalPlots plots;
  PointCloud scored_model;  // clouds only: the model as scored, in the reference frame, with a "distance" field
  std::filesystem::path out_dir;  // where Evaluate wrote eval.json, distances.ply and report.html
};

// Reads the model and the references named by `options`, registers, scores, and writes
// <out>/eval.json, <out>/distances.ply (the model with a "distance" scalar field, in the
// reference frame) and <out>/report.html. Throws kUsage for missing options, kBadInput for
// unreadable, empty, mis-scaled (millimetres) or non-overlapping inputs, naming the file.
// `record`: the scale stage's record of the model (its estimate and segments), reported beside the
// scores. It is LoadEvalInputs, EvaluateInputs and WriteEvalOutputs (below) in turn.
struct EvalRecord;
EvalResult Evaluate(const EvalOptions& options);
EvalResult Evaluate(const EvalOptions& options, const EvalRecord& record);

// Helpers for the command line.
// "auto", "poses", "transform", "features", "identity"; kUsage otherwise.
InitialAlignment ParseInitialAlignment(const std::string& name);
// "m", "cm", "mm", "in", "ft" or a positive factor ("0.001") -> metres per reference unit; kUsage otherwise.
double ParseUnitScale(const std::string& unit);
// A rigid 4x4 model -> reference from a file: 16 numbers (row-major text) or JSON with "matrix"
// (as transform.json). Refuses (kBadInput) a matrix that scales: evaluate never rescales.
Eigen::Matrix4d ReadRigidTransform(const std::filesystem::path& path);

// ---------------------------------------------------------------------------------------------
// Building blocks (used by Evaluate, exposed for tests and other tools).

// Reference clouds by extension: .ply, .pcd, .xyz/.txt/.csv (io), .pts (Leica: count line, then
// x y z [intensity] [r g b]), .ptx (Leica scans with their 4x4 registration; zero points dropped),
// .las (1.2-1.4, point formats 0-3). Empty files are refused.
PointCloud ReadReferenceCloud(const std::filesystem::path& path);
PointCloud ReadPts(const std::filesystem::path& path);
PointCloud ReadPtx(const std::filesystem::path& path);
PointCloud ReadLas(const std::filesystem::path& path);

struct ReferencePose {
  std::string name;  // image name ("" for TUM samples)
  double timestamp = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_cam_to_world = Eigen::Matrix3d::Identity();
};
// A COLMAP model folder, a Strecha gt_dense_cameras folder (*.camera), a synthetic truth.json,
// or a TUM trajectory (timestamp tx ty tz qx qy qz qw, camera to world).
std::vector<ReferencePose> ReadReferencePoses(const std::filesystem::path& path);

// Camera centres of the model matched to the reference: by image name, then by file stem, then
// (references with timestamps) by the timestamp in the image's file name, interpolating the
// trajectory. Returns pairs (model centre, reference centre) and their names.
struct PoseMatch {
  std::string name;
  Eigen::Vector3d model = Eigen::Vector3d::Zero(), reference = Eigen::Vector3d::Zero();
  Eigen::Matrix3d reference_R_cam_to_world = Eigen::Matrix3d::Identity();  // interpolated (slerp) like the centre
};
std::vector<PoseMatch> MatchPoses(const std::vector<std::pair<std::string, Eigen::Vector3d>>& model_centres,
                                  const std::vector<ReferencePose>& reference, double max_timestamp_gap_s);

// Camera-centre fits use FitSimilarity (metricsfm/similarity.hpp).

// The rotation from model to reference that best maps the model's camera orientations onto the
// reference's (chordal mean of R_ref_cam_to_world * R_model_world_to_cam over the pairs), and the
// rms angle of the pairs about it in degrees. Needs at least one pair.
struct OrientationFit {
  Eigen::Matrix3d model_to_reference = Eigen::Matrix3d::Identity();
  double rms_deg = 0;
};
OrientationFit FitOrientations(const std::vector<Eigen::Matrix3d>& model_world_to_cam,
                               const std::vector<Eigen::Matrix3d>& reference_cam_to_world);

// Distance from every query to its nearest point of `target`, by a k-d tree (our own, exact), on
// `threads` threads (0: all cores).
std::vector<float> NearestDistances(const std::vector<Eigen::Vector3f>& queries,
                                    const std::vector<Eigen::Vector3f>& target, int threads = 0);
DistanceStats Summarize(std::vector<float> distances);

// Registration (point-to-plane ICP, voxel downsampling, normals, FPFH + RANSAC) is the geometry
// library's; evaluation uses it under these names.
using geometry::AlignByFeatures;
using geometry::Downsample;
using geometry::EstimateNormals;
using geometry::IcpOptions;
using geometry::IcpResult;
using geometry::RefineIcp;

// ---------------------------------------------------------------------------------------------
// Evaluate's three parts: loading, the evaluation of loaded data (no files read or written), and
// writing.

// The scale stage's record beside the model, as JSON texts ("" = absent): eval.json reports the
// furniture heights of its evidence against the reference, and copies the estimate and the run's
// stages.
struct EvalRecord {
  std::string transform_json;  // the estimate and its evidence (transform.json)
  std::string segments_json;   // the aligned segments, for the evidence's centroids (segments.json)
  std::string report_json;     // the run's stages (report.json)
  std::vector<std::string> warnings;  // files there but not readable JSON (then ignored)
};

struct EvalInputs {
  // The model, in metres: its points (from cloud_file, else the COLMAP model's) and its cameras.
  std::filesystem::path cloud_file;  // "" = the points of the COLMAP model
  std::filesystem::path model_dir;   // the COLMAP model, "" = none (then no cameras)
  PointCloud cloud;
  std::vector<std::pair<std::string, Eigen::Vector3d>> centres;  // image name, camera centre
  std::map<std::string, Eigen::Matrix3d> world_to_cam;            // camera rotations by image name
  // The references. Their file names only name them in messages and eval.json.
  bool has_reference = false;
  std::filesystem::path reference_file;
  PointCloud reference;  // in metres: reference_unit_scale applied
  double reference_unit_scale = 1;
  bool has_reference_poses = false;
  std::filesystem::path reference_poses_file;
  std::vector<ReferencePose> reference_poses;
  EvalRecord record;
  std::vector<std::string> warnings;                          // from loading (reference units)
  std::vector<std::pair<std::string, double>> step_seconds;  // load_model, load_reference
};

// Reads options.model_dir and/or options.cloud, options.reference (turned into metres, see
// EvalOptions::reference_unit_scale) and options.reference_poses; the record is left empty (see
// ReadEvalRecord). Throws kUsage without a model, kBadInput for unreadable, empty or mis-scaled
// inputs, naming the file. Advances `progress` twice.
EvalInputs LoadEvalInputs(const EvalOptions& options, Progress* progress = nullptr);
// The record from its three files; each may be absent.
EvalRecord ReadEvalRecord(const std::filesystem::path& transform_json, const std::filesystem::path& segments_json,
                          const std::filesystem::path& report_json);

// Registers and scores loaded inputs with the settings of `options` (none of its paths):
// kUsage without a reference or with an initial alignment the inputs cannot give, kBadInput
// when too few poses match or the clouds do not overlap. Advances `progress` three times.
EvalResult EvaluateInputs(const EvalInputs& inputs, const EvalOptions& options, Progress* progress = nullptr);

// Writes <out_dir>/eval.json, distances.ply (clouds only) and, with `write_report`, report.html.
void WriteEvalOutputs(const EvalInputs& inputs, const EvalResult& result, const std::filesystem::path& out_dir,
                      bool write_report);
// The output folder beside the model when none is given: <cloud or COLMAP model>_eval.
std::filesystem::path DefaultEvalOutDir(const EvalInputs& inputs);

}  // namespace metricsfm
