// The workspace folder: where each stage's files live, which stages are done (for resuming),
// and WS/report.json with each stage's timings and counts.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace metricsfm {

class Workspace {
 public:
  explicit Workspace(std::filesystem::path root);  // creates the folder

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path log_dir() const { return root_ / "log"; }
  std::filesystem::path database() const { return root_ / "database.db"; }
  std::filesystem::path sparse() const { return root_ / "sparse"; }
  std::filesystem::path sparse_model() const { return root_ / "sparse" / "0"; }
  std::filesystem::path dense() const { return root_ / "dense"; }
  std::filesystem::path frames() const { return root_ / "frames"; }
  std::filesystem::path report() const { return root_ / "report.json"; }
  std::filesystem::path ingest_list() const { return root_ / "ingest.json"; }
  // The image folder the sparse stage read (ingest.json "folder": the user's folder, or WS/frames
  // for a video); empty when there is no ingest list. Throws kBadInput for an unreadable list.
  std::filesystem::path ImageFolder() const;

  // Resume: a stage is done when WS/state/<stage>.json holds the same fingerprint (a digest of
  // its inputs and options). A stage that reruns clears its own and every later stage's mark.
  bool StageDone(const std::string& stage, const std::string& fingerprint) const;
  void MarkStageDone(const std::string& stage, const std::string& fingerprint);
  void ClearStage(const std::string& stage);

  // Adds or replaces one stage's figures in report.json (written atomically).
  void RecordStage(const std::string& stage, const std::vector<std::pair<std::string, double>>& figures);
  void AddWarning(const std::string& warning);

 private:
  std::filesystem::path root_;
};

// A stable hex digest of a text (FNV-1a 64), for stage fingerprints.
std::string Fingerprint(const std::string& text);

}  // namespace metricsfm
