// The workspace folder: every path of every artifact (docs/formats.md), which stages are done
// (for resuming), and WS/report.json with each stage's figures, options and warnings. Nothing else
// in metricsfm spells a workspace path.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "metricsfm/options.hpp"

namespace metricsfm {

// The stages in pipeline order: rerunning one invalidates every stage after it.
const std::vector<std::string>& PipelineStages();

class Workspace {
 public:
  explicit Workspace(std::filesystem::path root);  // creates the folder

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path log_dir() const { return root_ / "log"; }
  std::filesystem::path state_dir() const { return root_ / "state"; }
  std::filesystem::path report() const { return root_ / "report.json"; }
  std::filesystem::path report_html() const { return root_ / "report.html"; }
  // sparse
  std::filesystem::path ingest_list() const { return root_ / "ingest.json"; }
  std::filesystem::path frames() const { return root_ / "frames"; }
  // The images under safe names (links, or decoded HEIF copies). Not "images": COLMAP projects
  // keep the user's photos there, and this folder is replaced whole.
  std::filesystem::path images() const { return root_ / "image_links"; }
  std::filesystem::path images_tmp() const { return root_ / "image_links.tmp"; }
  std::filesystem::path database() const { return root_ / "database.db"; }
  std::filesystem::path database_tmp() const { return root_ / "database.db.new"; }
  // Retrieval pairing's visual vocabulary (ours), and COLMAP's vocabulary tree (--matching-backend colmap).
  std::filesystem::path vocabulary() const { return root_ / "vocabulary.bin"; }
  std::filesystem::path colmap_vocab_tree() const { return root_ / "vocab_tree.bin"; }
  std::filesystem::path sparse() const { return root_ / "sparse"; }
  std::filesystem::path sparse_model() const { return root_ / "sparse" / "0"; }
  std::filesystem::path sparse_models_list() const { return root_ / "sparse_models.json"; }
  std::filesystem::path sparse_tmp() const { return root_ / "sparse.tmp"; }
  std::filesystem::path sparse_staged() const { return root_ / "sparse.new"; }
  std::filesystem::path sparse_previous() const { return root_ / "sparse.previous"; }  // while a second mapping runs
  std::filesystem::path rematch_pairs() const { return root_ / "rematch_pairs.txt"; }  // COLMAP matcher's list, while it runs
  // dense
  std::filesystem::path dense() const { return root_ / "dense"; }
  std::filesystem::path dense_tmp() const { return root_ / "dense.tmp"; }
  // The sparse model cut to the images the dense stage uses (DenseOptions::max_images), while it runs.
  std::filesystem::path dense_views_tmp() const { return root_ / "dense_views.tmp"; }
  std::filesystem::path fused_cloud() const { return root_ / "dense" / "fused.ply"; }
  // align + segment
  std::filesystem::path aligned() const { return root_ / "aligned"; }  // the file names: artifacts.hpp
  std::filesystem::path segments_json() const { return aligned() / "segments.json"; }
  // scale + refine
  std::filesystem::path metric() const { return root_ / "metric"; }
  std::filesystem::path transform() const { return root_ / "metric" / "transform.json"; }
  std::filesystem::path unscaled() const { return root_ / "metric" / "unscaled"; }
  // measure
  std::filesystem::path room_json() const { return root_ / "metric" / "room.json"; }
  std::filesystem::path mesh() const { return root_ / "metric" / "mesh.ply"; }
  std::filesystem::path floor_plan_svg() const { return root_ / "metric" / "floor_plan.svg"; }
  std::filesystem::path floor_plan_dxf() const { return root_ / "metric" / "floor_plan.dxf"; }
  // evaluate
  std::filesystem::path eval() const { return root_ / "eval"; }
  std::filesystem::path eval_json() const { return root_ / "eval" / "eval.json"; }
  // A batch scene's task record (docs/batch.md) and the output of its commands.
  std::filesystem::path batch_task() const { return root_ / "batch_task.json"; }
  std::filesystem::path batch_log() const { return root_ / "log" / "batch.log"; }

  // The image folder COLMAP reads: WS/image_links (the images under their safe names), or for a
  // workspace written before those, ingest.json's "folder"; empty when there is no ingest list.
  // Throws kBadInput for an unreadable list.
  std::filesystem::path ImageFolder() const;

  // Resume: a stage is done when WS/state/<stage>.json holds the same fingerprint (a digest of
  // its inputs and options). ClearStage forgets the stage and every stage after it.
  bool StageDone(const std::string& stage, const std::string& fingerprint) const;
  void MarkStageDone(const std::string& stage, const std::string& fingerprint);
  void ClearStage(const std::string& stage);
  // The fingerprint a done stage was marked with ("" when it is not done).
  std::string StageFingerprint(const std::string& stage) const;

  // Replaces one stage's entry in report.json (written atomically): its figures, the options it
  // ran with, and its warnings (the top-level "warnings" list is rebuilt from every stage's, so a
  // rerun never repeats one).
  void RecordStage(const std::string& stage, const std::vector<std::pair<std::string, double>>& figures,
                   const OptionList& options = {}, const std::vector<std::string>& warnings = {});
  // A stage that resumed: its entry keeps its figures and gains "resumed": 1.
  void RecordResumed(const std::string& stage);
  // Replaces only the warnings of `stage`.
  void SetWarnings(const std::string& stage, const std::vector<std::string>& warnings);

 private:
  std::filesystem::path root_;
};

// A stable hex digest of a text (FNV-1a 64), for stage fingerprints.
std::string Fingerprint(const std::string& text);
// The digest of a file's bytes ("" when it does not exist).
std::string FileFingerprint(const std::filesystem::path& file);

}  // namespace metricsfm
