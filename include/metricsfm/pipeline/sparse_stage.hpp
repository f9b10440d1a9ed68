// The sparse stages' controllers: video keyframes, ingest, features, matching and mapping into a
// workspace. Each is skipped when its outputs exist for the same inputs and options (resume) and
// records itself in WS/report.json; RunSparse runs them in order.
#pragma once

#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "metricsfm/features.hpp"
#include "metricsfm/ingest.hpp"
#include "metricsfm/options.hpp"
#include "metricsfm/pipeline/workspace.hpp"
#include "metricsfm/sfm/matching.hpp"
#include "metricsfm/sfm/retrieval.hpp"

namespace metricsfm {

enum class MatcherKind { kAuto, kExhaustive, kSequential, kRetrieval };
enum class MatchingBackend { kOurs, kColmap };  // OpenCV FLANN + RANSAC, or COLMAP's CPU matchers
// COLMAP's incremental `mapper`, or its `hierarchical_mapper` (the pair graph cut into overlapping
// clusters of at most a leaf's images, each mapped on its own, then merged).
enum class MapperKind { kAuto, kIncremental, kHierarchical };

// "auto", "exhaustive", "sequential", "retrieval" / "ours", "colmap"; kUsage naming `flag` for another word.
MatcherKind ParseMatcherKind(const std::string& name, const std::string& flag = "--matcher");
MatchingBackend ParseMatchingBackend(const std::string& name, const std::string& flag = "--matching-backend");
const char* MatcherKindName(MatcherKind kind);
const char* MatchingBackendName(MatchingBackend backend);
// "auto", "incremental", "hierarchical"; kUsage naming `flag` for another word.
MapperKind ParseMapperKind(const std::string& name, const std::string& flag = "--mapper");
const char* MapperKindName(MapperKind kind);

struct SparseOptions {
  std::filesystem::path images;     // folder of photos, or
  std::filesystem::path video;      // a video: keyframes go to WS/frames/
  IngestOptions ingest;
  VideoOptions video_options;
  FeatureOptions features;
  MatchOptions match;
  RetrievalOptions retrieval;
  MatcherKind matcher = MatcherKind::kAuto;
  MatchingBackend matching_backend = MatchingBackend::kOurs;
  int sequential_overlap = 10;
  std::size_t exhaustive_limit = 80;  // auto: exhaustive up to this many photos, retrieval beyond
  MapperKind mapper = MapperKind::kAuto;
  int leaf_images = 500;               // hierarchical: COLMAP's leaf_max_num_images (--mapper-leaf-images)
  std::size_t hierarchical_limit = 1000;  // auto: incremental up to this many images, hierarchical beyond
  // COLMAP's Mapper.ba_global_images_ratio and ba_global_points_ratio (--mapper-global-ba-ratio): a
  // global bundle adjustment once the model has grown by this factor since the last. 0 = auto:
  // COLMAP's own 1.1 up to wide_global_ba_above images, its video preset's 1.4 beyond, where the
  // adjustments are most of the mapping (the final one runs either way; docs/benchmarks.md). Small
  // models keep COLMAP's step: their cameras are as good either way, but the clouds differ a
  // little and results downstream with them.
  double global_ba_ratio = 0;
  std::size_t wide_global_ba_above = 100;
  // COLMAP's Mapper.abs_pose_min_num_inliers (--mapper-min-pose-inliers): the 2D-3D inliers an image
  // needs to be registered. COLMAP's 30 suits collections whose images each see hundreds of
  // triangulated points; a room reaches its corners and doorways through one or two neighbours,
  // whose few triangulated points leave such an image at 12-30 inliers. Its inlier ratio (25 %)
  // still guards against a chance pose (the values walked in docs/benchmarks.md).
  int min_pose_inliers = 12;
  // Images the largest model lacks (a room seen from the next only through its doorway) are
  // matched with every image they were not paired with, and the mapping is run again when any of
  // those pairs verifies; skipped when that would be more than rematch_max_pairs pairs
  // (--no-rematch-unregistered: one mapping as it came out).
  bool rematch_unregistered = true;
  std::size_t rematch_max_pairs = 20000;
  // Models that share registered images with the largest (COLMAP's next model may register some
  // of the first's images) are joined to it through those cameras and adjusted together
  // (--no-join-models: the models as the mapper left them).
  bool join_models = true;
  // A known calibration, as COLMAP's ImageReader.camera_model / camera_params: every camera gets
  // this model (a COLMAP name, e.g. "PINHOLE") and these parameters in COLMAP's order instead of
  // SIMPLE_RADIAL from EXIF. Empty: estimated by the mapper from the EXIF or default prior.
  std::string camera_model;
  std::vector<double> camera_params;
  bool fix_intrinsics = false;         // the mapper keeps focal length, principal point and distortion
  bool force = false;                  // redo every stage
  int threads = 0;
  std::string colmap;                  // explicit binary, else $METRICSFM_COLMAP, else PATH
  bool verbose = false;

  void Check() const;  // kUsage naming the flag
};

// The global adjustment step the mapper gets for `images` images (SparseOptions::global_ba_ratio).
double ResolveGlobalBaRatio(const SparseOptions& options, std::size_t images);
// How many of a mapper's models (their registered image ids, the largest first) are models of their
// own: the largest, and each holding an image the largest does not. The hierarchical mapper leaves
// each cluster's model beside the merged one, though all its images are in it (report.json models).
std::size_t DistinctModels(const std::vector<std::set<std::uint32_t>>& image_ids);

struct SparseSummary {
  std::size_t images = 0, registered = 0, points = 0, models = 0;
  int video_frames = 0;  // frames decoded, for a video
  double mean_reprojection_error = 0;
  std::vector<std::string> stages_run, stages_skipped, warnings;
};

// Produces WS/database.db and WS/sparse/0 (the largest model). Throws kReconstructionFailed
// when mapping registers fewer than three images, kBadInput for unusable input or a workspace
// that holds another scene (unless force).
SparseSummary RunSparse(const SparseOptions& options, Workspace& ws);

}  // namespace metricsfm
