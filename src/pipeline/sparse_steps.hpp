// Internal to the sparse stage controller: the state its steps share, and the two steps that
// drive COLMAP (matching with its CPU matchers or ours, mapping), in sparse_mapping.cpp.
#pragma once

#include <filesystem>
#include <string>

#include "metricsfm/ingest.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "metricsfm/pipeline/sparse_stage.hpp"

namespace metricsfm {

struct SparseRun {
  const SparseOptions& opt;
  Workspace& ws;
  ColmapRunner colmap;
  ColmapRunOptions run_opts;
  int threads = 1;
  SparseSummary summary;
};

// Each returns its fingerprint, or the model it adopted into WS/sparse.
std::string RunMatching(SparseRun& run, const IngestResult& in, const std::string& fp_features);
Reconstruction RunMapping(SparseRun& run, const IngestResult& in, const std::filesystem::path& images_dir,
                          const std::string& fp_matching);

}  // namespace metricsfm
