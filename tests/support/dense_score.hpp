// Scoring a fused cloud against a synthetic room's truth (tests and bench_dense): the
// similarity from reconstructed camera centres to truth.json's maps the cloud into metres, then
// accuracy (fused points near the true surface) and completeness (visible scan points near a
// fused point).
#pragma once

#include <cmath>
#include <filesystem>
#include <string>

#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/synth.hpp"

namespace metricsfm::test {

struct DenseScore {
  std::size_t fused = 0, scan_visible = 0;
  double within_2cm = 0, within_5cm = 0;  // fractions of fused points
  double completeness_5cm = 0;            // fraction of visible scan points with a fused point within 5 cm
  double median_error_m = 0;
  // Completeness by kind of surface: floor, walls, ceiling, furniture (-1 where none visible).
  double completeness_floor = -1, completeness_walls = -1, completeness_ceiling = -1, completeness_furniture = -1;
  // Within 2 cm by the kind of the nearest true surface, and the share of fused points on walls.
  double within_2cm_floor = -1, within_2cm_walls = -1, within_2cm_ceiling = -1, within_2cm_furniture = -1;
  double walls_share = 0;
  double visible_walls_share = 0;         // walls' share of the visible scan points (completeness)
  // Median signed distance (m) of the fused points whose nearest true surface is the floor, and of
  // those on the walls facing +x, -x, +y, -y, along the surface's normal (towards the free space
  // it was seen from; NaN where none): a wall whose points all sit behind it is biased, not noisy.
  double floor_offset_m = std::nan("");
  double wall_offset_m[4] = {std::nan(""), std::nan(""), std::nan(""), std::nan("")};
  double fit_rms_m = 0, fit_scale = 0;    // camera-centre similarity
  std::string Text() const;
};

// Camera centres of truth.json by image name.
std::map<std::string, Eigen::Vector3d> TruthCenters(const std::filesystem::path& truth_json);

// `scene` gives visibility: a scan point counts when at least `min_views` truth cameras see it
// unoccluded (two: what no multi-view method can reconstruct is left out);
// `scan` is the dataset's scan.ply (metres, with normals).
DenseScore ScoreDense(const PointCloud& fused, const Reconstruction& model, const std::filesystem::path& truth_json,
                      const PointCloud& scan, const SynthScene& scene, int min_views = 2);

}  // namespace metricsfm::test
