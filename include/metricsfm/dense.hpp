// The dense stage: the sparse model's images undistorted by `colmap image_undistorter` into
// WS/dense (COLMAP's undistorted workspace), a depth and a normal map per image, and
// `colmap stereo_fusion` fusing them into WS/dense/fused.ply (xyz, normal, rgb).
//
// Depth maps come from our own CPU multi-view stereo (PatchMatch with slanted planes and NCC
// over source views picked by sparse co-visibility and triangulation angle, at a reduced working
// resolution, then multi-view geometric filtering), or from `colmap patch_match_stereo` when the
// colmap binary has CUDA. Either way the maps are in COLMAP's format and names, so COLMAP's own
// tools (and ours) read both.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "metricsfm/options.hpp"

namespace metricsfm {

struct Reconstruction;

// ---------------------------------------------------------------------------------------------
// COLMAP's Mat<float> file (stereo/depth_maps/*.bin, stereo/normal_maps/*.bin): a text header
// "width&height&channels&" followed by float32 little-endian values stored channel by channel
// (planar): value(row, col, c) is at index c * width * height + row * width + col. Depth maps have
// one channel (0 = no depth); normal maps three (unit normal in the camera frame, pointing
// towards the camera).
struct DenseMap {
  int width = 0, height = 0, channels = 0;
  std::vector<float> data;

  DenseMap() = default;
  DenseMap(int w, int h, int c, float fill = 0.0f)
      : width(w), height(h), channels(c), data(static_cast<std::size_t>(w) * h * c, fill) {}
  float& at(int row, int col, int c = 0) {
    return data[(static_cast<std::size_t>(c) * height + row) * width + col];
  }
  float at(int row, int col, int c = 0) const {
    return data[(static_cast<std::size_t>(c) * height + row) * width + col];
  }
  bool operator==(const DenseMap&) const = default;
};

// Throws kBadInput naming the file for a malformed header or a size that disagrees with it.
DenseMap ReadColmapMat(const std::filesystem::path& path);
// Written atomically.
void WriteColmapMat(const DenseMap& map, const std::filesystem::path& path);

// Paths of COLMAP's undistorted workspace (`image_undistorter --output_type COLMAP`).
struct DenseLayout {
  std::filesystem::path root;  // WS/dense
  std::filesystem::path images() const { return root / "images"; }
  std::filesystem::path sparse() const { return root / "sparse"; }
  std::filesystem::path stereo() const { return root / "stereo"; }
  std::filesystem::path depth_maps() const { return root / "stereo" / "depth_maps"; }
  std::filesystem::path normal_maps() const { return root / "stereo" / "normal_maps"; }
  std::filesystem::path patch_match_cfg() const { return root / "stereo" / "patch-match.cfg"; }
  std::filesystem::path fusion_cfg() const { return root / "stereo" / "fusion.cfg"; }
  std::filesystem::path fused() const { return root / "fused.ply"; }
  // <image>.<kind>.bin, kind "photometric" or "geometric" (image names may contain '/').
  std::filesystem::path depth_map(const std::string& image, const std::string& kind) const {
    return depth_maps() / (image + "." + kind + ".bin");
  }
  std::filesystem::path normal_map(const std::string& image, const std::string& kind) const {
    return normal_maps() / (image + "." + kind + ".bin");
  }
};

// ---------------------------------------------------------------------------------------------
// Our CPU multi-view stereo on an undistorted workspace.
struct MvsOptions {
  int max_image_size = 512;     // working resolution: longer side in pixels (0 = as undistorted)
  // ... and at most this fraction of the undistorted image's longer side (0 = no such limit).
  // Matching 9x9 windows at nearly full resolution sees sensor noise and JPEG blocks, which the
  // INTER_AREA reduction averages out. Measured (docs/dense.md): 800x600 rooms at 512 px meet the
  // 2 cm target that 400 px misses; the TUM 640x480 frames at 512 px (0.8) gave a cloud whose
  // desk the segmentation merged into one segment and the scale stage refused, at 0.64 (410 px)
  // they do not.
  double max_image_scale = 0.64;
  int num_sources = 4;          // source views per reference image
  int best_sources = 2;         // the cost of a hypothesis is the mean of its best views' costs
  int window_radius = 4;        // NCC window half size, in working pixels
  int window_step = 2;          // sample every window_step pixels inside the window
  int iterations = 3;           // PatchMatch red-black iterations
  double min_triangulation_angle_deg = 3;  // source views need this median angle to the sparse points
  double max_cost = 0.8;        // 1 - NCC above which a pixel gets no depth
  double min_texture = 0.002;   // standard deviation of the window (grey 0..1) below which no depth
  // Geometric filtering: a depth is kept when at least min_consistent source maps agree within
  // max_reprojection_px (working pixels) after the round trip and max_relative_depth.
  int min_consistent = 2;
  double max_reprojection_px = 2.0;
  double max_relative_depth = 0.01;
  // Weak texture (see src/dense/planar_fill.cpp): large scene planes fitted to the filtered
  // depths give depths to empty pixels on them that the other views confirm.
  bool plane_fill = true;
  int max_planes = 12;
  double plane_min_share = 0.01;        // of the sampled precise filtered points
  double plane_fit_max_cost = 0.3;      // precise: PatchMatch cost (1 - NCC) at most this
  double plane_inlier_distance = 0.004; // of the median depth
  double plane_max_normal_deg = 20;     // point normal against the plane's
  double plane_cell = 0.02;             // occupancy cell on a plane, of the median depth
  double plane_close = 0.15;            // gaps in a plane's occupancy closed up to this, same unit
  int plane_ransac_iterations = 400;
  bool plane_manhattan_walls = true;    // walls from a Manhattan layout instead of RANSAC
  bool plane_inner_walls = true;        // with it, faces inside those walls (an L-shaped room's inner corner)
  double plane_max_incidence_deg = 80;  // rays this oblique to a plane get no depth from it
  double plane_free_space = 0.02;       // relative depth by which a source seeing behind vetoes
  double plane_uniform_std = 0.01;      // window std (grey 0..1) below which brightness is compared
  double plane_max_brightness_difference = 0.02;
  double plane_min_ncc = 2;             // > 1: textured windows keep PatchMatch's verdict
  int plane_min_views = 2;              // source views that must look the same
  int threads = 0;              // 0 = all cores
  unsigned seed = 1;            // random initialisation (deterministic per image)

  void Check() const;           // kUsage naming the option
  OptionList ToList() const;    // what changes the output (not threads)
};

struct MvsSummary {
  std::size_t images = 0;
  std::size_t valid_photometric = 0, valid_geometric = 0;  // pixels with a depth, all images
  int width = 0, height = 0;    // working resolution of the first image
  double stereo_seconds = 0, filter_seconds = 0;
  std::size_t scene_planes = 0, plane_filled = 0;  // plane_fill: planes found, pixels given depth
  double plane_seconds = 0;
};

// Reads <dense>/sparse and <dense>/images, computes a depth and normal map per image and writes
// <image>.photometric.bin and <image>.geometric.bin (filtered) under <dense>/stereo, with
// fusion.cfg listing every image. Throws kBadInput for a missing or unreadable workspace.
MvsSummary ComputeDepthMaps(const std::filesystem::path& dense_dir, const MvsOptions& options);

// At most `max_images` of the model's registered images for the dense stage (all when it has no
// more, or max_images is 0), by farthest-point sampling over their poses: a pose's distance to
// another is that between their centres plus the arc their optical axes sweep at the median
// viewing distance. Ids in ascending order; the lowest id is always kept.
std::vector<std::uint32_t> SelectDenseViews(const Reconstruction& model, std::size_t max_images);
// The model restricted to `image_ids`: their cameras, and the points two or more of them see
// with those observations only.
Reconstruction SubsetModel(const Reconstruction& model, const std::vector<std::uint32_t>& image_ids);

struct FusionOptions {          // passed to `colmap stereo_fusion` as --StereoFusion.*
  int min_num_pixels = 3;
  double max_reproj_error = 2;
  double max_depth_error = 0.005;
  double max_normal_error = 45;  // degrees; our normals are noisier than COLMAP's

  void Check() const;
  OptionList ToList() const;
};

}  // namespace metricsfm
