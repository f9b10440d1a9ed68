// The dense stage's controller: the sparse model's images undistorted by `colmap
// image_undistorter` into WS/dense, depth and normal maps (our CPU stereo, or COLMAP's on a CUDA
// build), and `colmap stereo_fusion` into WS/dense/fused.ply. Resumable; recorded in report.json.
#pragma once

#include <filesystem>
#include <string>

#include "metricsfm/dense.hpp"
#include "metricsfm/options.hpp"
#include "metricsfm/pipeline/workspace.hpp"

namespace metricsfm {

enum class DenseBackend { kAuto, kCpu, kColmap };  // auto: COLMAP's when it has CUDA, else ours
// "auto", "cpu", "colmap"; kUsage naming `flag` for another word.
DenseBackend ParseDenseBackend(const std::string& name, const std::string& flag = "--dense-backend");

struct DenseOptions {
  DenseBackend backend = DenseBackend::kAuto;
  std::filesystem::path images;   // the sparse stage's image folder; empty = read WS/ingest.json
  int undistort_max_image_size = 0;  // image_undistorter --max_image_size (0 = full size)
  int colmap_max_image_size = 800;   // patch_match_stereo --PatchMatchStereo.max_image_size
  // Depth maps of at most this many registered images (SelectDenseViews; 0 = all): a long video's
  // keyframes repeat the same surface, and the stereo's time grows with each image.
  int max_images = 400;
  MvsOptions mvs;
  FusionOptions fusion;
  bool force = false;             // redo even when the outputs exist for the same inputs
  int threads = 0;
  std::string colmap;             // explicit binary, else $METRICSFM_COLMAP, else PATH
  bool verbose = false;

  void Check() const;             // kUsage naming the option
};

struct DenseSummary {
  std::string backend;            // "cpu" or "colmap"
  std::size_t images = 0, fused_points = 0;
  std::size_t model_images = 0;   // registered in the sparse model (images: those given depth maps)
  double seconds = 0, undistort_seconds = 0, stereo_seconds = 0, fusion_seconds = 0;
  MvsSummary mvs;                 // cpu backend: pixels with a depth before and after filtering
  bool skipped = false;           // resumed: outputs existed for the same inputs and options
};

// WS/sparse/0 + images -> WS/dense (undistorted workspace, depth/normal maps) -> WS/dense/fused.ply.
// Built in WS/dense.tmp and moved over WS/dense only when fusion produced points, so a failure
// never destroys an earlier result. Throws kBadInput when the sparse model or the image folder is
// missing, kExternalTool when backend kColmap is asked of a colmap without CUDA (or colmap
// fails), kReconstructionFailed when fusion yields no points.
DenseSummary RunDense(const DenseOptions& options, Workspace& ws);

}  // namespace metricsfm
