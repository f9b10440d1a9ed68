// The align stage's controller (gravity, floor, plane segments into WS/aligned) and the scene
// source both it and the scale stage read: the workspace's dense cloud (else its sparse points)
// with its cameras, any COLMAP model, or a bare point cloud.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "metricsfm/align.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/options.hpp"
#include "metricsfm/pipeline/workspace.hpp"
#include "metricsfm/segment.hpp"

namespace metricsfm {

struct SourceOptions {
  std::filesystem::path model;   // a COLMAP model instead of the workspace's sparse/0
  std::filesystem::path cloud;   // a point cloud (PLY, PCD, XYZ) instead of any model
  std::filesystem::path images;  // the model's images (up from their vertical edges); "" = the workspace's
  bool image_lines = true;       // false: up from the cameras and planes only

  void Check() const;            // kUsage / kBadInput naming --model, --cloud or --images
};

// The workspace a source's results go to: `workspace` when given, else beside the model or cloud
// (DIR_metric for --model DIR, NAME_metric for --cloud NAME.ply).
std::filesystem::path SourceWorkspace(const SourceOptions& source, const std::filesystem::path& workspace);

// The files a source reads, and their digest (what the align and scale stages resume on).
struct SourceFiles {
  std::filesystem::path model;    // a COLMAP model folder, or "" (a bare cloud)
  std::filesystem::path cloud;    // the cloud, or "" (the model's points)
  std::filesystem::path images;   // the model's images, when known and image_lines
  std::string fingerprint;        // digest of the files' bytes and the image folder
};
// Throws kBadInput naming what is missing.
SourceFiles FindSource(const SourceOptions& source, const Workspace& ws);

struct SceneSource {
  PointCloud cloud;
  std::optional<Reconstruction> model;
  std::string name;               // for messages
  std::filesystem::path images;
  std::string fingerprint;
};
SceneSource LoadSource(const SourceFiles& files);

struct AlignStageOptions {
  SourceOptions source;
  AlignOptions align;
  SegmentOptions segment;
  bool force = false;  // realign even when WS/aligned is current
  int threads = 0;

  void Check() const;
};

struct AlignSummary {
  AlignedScene scene;             // resumed: the alignment and the segments only (no clouds)
  std::string source;             // the cloud's name
  std::string fingerprint;        // the stage's: the source's and the options'
  std::size_t horizontal_segments = 0;
  bool resumed = false;           // WS/aligned was current for the same source and options
  double seconds = 0;
};

// Source -> WS/aligned (WriteAlignedScene); resumes when WS/aligned holds the result of the same
// source and options. Errors as AlignAndSegment.
AlignSummary RunAlign(const AlignStageOptions& options, Workspace& ws);

}  // namespace metricsfm
