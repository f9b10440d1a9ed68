// Typed readers and writers of the workspace's JSON artifacts (docs/formats.md). Writers write
// under a temporary name and rename; readers throw kBadInput naming the file and the problem.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "metricsfm/align.hpp"
#include "metricsfm/ingest.hpp"
#include "metricsfm/measure.hpp"
#include "metricsfm/refine.hpp"
#include "metricsfm/segment.hpp"

namespace metricsfm {

// ---------------------------------------------------------------- WS/ingest.json
struct IngestList {
  std::filesystem::path folder;          // absolute image folder the sparse stage read (the user's)
  std::vector<std::string> image_names;  // the user's names, in ingest order
  std::vector<std::string> image_files;  // their safe names in WS/image_links (COLMAP's names)
  bool staged = false;                   // "image_folder": "image_links" (older workspaces: COLMAP read `folder`)
};
void WriteIngestList(const std::filesystem::path& file, const IngestResult& ingest, const std::filesystem::path& folder);
IngestList ReadIngestList(const std::filesystem::path& file);

// ---------------------------------------------------------------- WS/sparse_models.json
// Which images each of COLMAP's models holds (the user's names; models[0] is WS/sparse/0, the
// result) and which images no model holds, so a user can see what was left out and where.
struct SparseModelsList {
  std::vector<std::vector<std::string>> models;
  std::vector<std::string> unregistered;  // in ingest order
};
void WriteSparseModelsList(const std::filesystem::path& file, const SparseModelsList& list);
SparseModelsList ReadSparseModelsList(const std::filesystem::path& file);

// ---------------------------------------------------------------- WS/aligned/
// alignment.json, segments.json, segments.ply (the labels), cloud.ply (the aligned cloud); the
// JSON files are written last, so a reader never sees a segments.json without its clouds.
void WriteAlignedScene(const std::filesystem::path& dir, const AlignedScene& scene);
AlignedScene ReadAlignedScene(const std::filesystem::path& dir);
void WriteAlignedOutputs(const std::filesystem::path& dir, const Alignment& alignment, const PointCloud& aligned,
                         const Segmentation& segmentation);
Alignment ReadAlignmentJson(const std::filesystem::path& file);
std::vector<PlaneSegment> ReadSegmentsJson(const std::filesystem::path& file);
std::optional<double> ReadCeilingHeight(const std::filesystem::path& file);  // nullopt when null
double ReadPointSpacing(const std::filesystem::path& file);

// ---------------------------------------------------------------- WS/metric/transform.json
struct TransformRecord {
  std::string status;                  // "ok", "ambiguous" (the best reading, asked for) or "undetermined"
  std::string reason;                  // undetermined: why
  double scale = 0, scale_sigma = 0, lo95 = 0, hi95 = 0;
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();  // ok: input -> metric; undetermined: input -> aligned
  double posterior = 0;
  std::string explanation, region;
  std::vector<std::string> warnings;
  bool metric() const { return status == "ok" || status == "ambiguous"; }  // a scale was written
};
// status "ok" or "ambiguous": the metric result of RunScale (docs/scale.md lists every key).
void WriteTransformJson(const std::filesystem::path& file, const MetricResult& result, const AlignedScene& scene,
                        const MetricOptions& options);
// status "undetermined": the reason and the input -> aligned matrix of the unscaled model.
void WriteUndeterminedTransformJson(const std::filesystem::path& file, const std::string& reason,
                                    const Eigen::Matrix4d& input_to_aligned, const std::string& region);
TransformRecord ReadTransformJson(const std::filesystem::path& file);

// ---------------------------------------------------------------- WS/metric/room.json
// docs/measure.md: width, length, ceiling_height, floor_area as {value, lo95, hi95, basis} (null
// where unknown), walls, outline, the scale they rest on.
void WriteRoomJson(const std::filesystem::path& file, const RoomMeasurements& room, double scale, double scale_sigma);

}  // namespace metricsfm
