// The mesh stage's controller: the metric cloud (WS/metric/fused.ply, metres, with normals) to a
// surface mesh, WS/metric/mesh.ply, through COLMAP's screened Poisson mesher (`poisson_mesher`,
// which the CPU build has). At COLMAP's defaults (depth 13, trim 10) the demo room's mesh is
// empty: a 150k-point room cannot support an octree that fine, and trim 10 then cuts every
// face. Depth 10 resolves about 1 cm in a 10 m room; trim 7 cuts the surface Poisson invents
// where the points are thin. What is left is checked against the cloud: the distance from each
// mesh vertex to its nearest point (the share farther than `far_m` is reported, not hidden).
#pragma once

#include <filesystem>
#include <string>

#include "metricsfm/options.hpp"
#include "metricsfm/pipeline/workspace.hpp"

namespace metricsfm {

struct MeshOptions {
  int depth = 10;        // --mesh-depth: the Poisson octree's depth (PoissonMeshing.depth)
  double trim = 7;       // --mesh-trim: faces on sample density below this go (PoissonMeshing.trim)
  double far_m = 0.05;   // a vertex farther than this from every point counts as invented
  // --mesh-spacing: Poisson gets one sample per voxel of this edge (0: every point). The stereo's
  // points are ~1 cm noisy, so samples closer than 2 cm add time, not detail (docs/measure.md).
  double sample_spacing_m = 0.02;
  bool force = false;
  int threads = 0;
  std::string colmap;
  bool verbose = false;

  void Check() const;    // kUsage naming --mesh-depth, --mesh-trim
  OptionList ToList() const;
};

struct MeshSummary {
  std::size_t vertices = 0, faces = 0;
  double median_distance_m = 0, p99_distance_m = 0;  // mesh vertex to the nearest cloud point
  double far_fraction = 0;                            // of the vertices, beyond far_m
  double seconds = 0;
  bool resumed = false;
  std::filesystem::path mesh;
};

// Throws kBadInput when WS/metric/fused.ply is missing, kScaleUndetermined when the workspace has
// no metric model, kReconstructionFailed when the mesh comes out empty (lower --mesh-trim).
MeshSummary RunMesh(const MeshOptions& options, Workspace& ws);

}  // namespace metricsfm
