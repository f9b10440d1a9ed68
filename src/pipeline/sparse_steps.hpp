// Internal to the sparse stage controller: the state its steps share, and the two steps that
// drive COLMAP (matching with its CPU matchers or ours, mapping), in sparse_mapping.cpp.
#pragma once

#include <filesystem>
#include <string>
#include <utility>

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

// What retrieval pairing did, for report.json's matching entry.
struct RetrievalFigures {
  std::size_t words = 0, capture_pairs = 0, retrieval_pairs = 0, bridge_pairs = 0, pieces = 0;
  std::size_t loop_verified_pairs = 0;  // sequential pairing: how many of its retrieval (loop) pairs verified
  bool vocabulary_cached = false;
  double vocabulary_seconds = 0, retrieval_seconds = 0;
};
// Retrieval pairs matched and verified with our matcher (retrieval_matching.cpp), or COLMAP's
// vocabulary tree and vocab_tree_matcher. `kind` kRetrieval: capture neighbours and the most
// similar images; kSequential: sequential pairs and loop-closure pairs beyond their window.
RetrievalFigures MatchWithRetrieval(SparseRun& run, const IngestResult& in, const std::string& fp_features,
                                    MatcherKind kind);
// `loop_images` > 0: COLMAP's sequential matcher with its loop detection over the same tree.
void MatchWithColmapVocabTree(SparseRun& run, int loop_images = 0);

// Each returns its fingerprint, or the model it adopted into WS/sparse.
std::string RunMatching(SparseRun& run, const IngestResult& in, const std::string& fp_features);
Reconstruction RunMapping(SparseRun& run, const IngestResult& in, const std::filesystem::path& images_dir,
                          const std::string& fp_matching);

// Moves COLMAP's models from WS/sparse.tmp into WS/sparse/0, 1, ... largest first: how many are
// models of their own (DistinctModels) and the largest.
std::pair<std::size_t, Reconstruction> AdoptModels(const Workspace& ws);

// What joining models through shared images did (sparse_join.cpp), for report.json's mapping entry.
struct JoinFigures {
  std::size_t tried = 0;          // models whose shared images gave a similarity
  std::size_t joined = 0;         // of those, joined to the largest
  std::size_t joined_images = 0;  // images the largest gained
};
// Models in WS/sparse that share registered images with the largest (`model`, sparse/0) are
// joined to it while any joins; WS/sparse, `count` and `model` then hold the result.
JoinFigures JoinModelsThroughSharedImages(SparseRun& run, const std::filesystem::path& images_dir, std::size_t& count,
                                          Reconstruction& model);

}  // namespace metricsfm
