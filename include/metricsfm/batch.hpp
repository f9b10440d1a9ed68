// Many scenes at once: the manifest that lists them (scenes.csv), the state of each scene's
// workspace, and the summary across scenes (docs/batch.md). Plain data and pure functions; the
// workspaces, the task runner and the engines are in metricsfm/pipeline/batch.hpp.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace metricsfm {

// One row of the manifest, its paths made absolute against the manifest's folder.
struct BatchScene {
  int row = 0;                              // the CSV record number, the header being row 1
  std::string id;                           // the workspace folder's name under the batch folder
  std::filesystem::path images, video;      // exactly one is set
  std::filesystem::path reference, reference_poses;  // either or both run `evaluate`
  std::vector<std::string> options;         // extra flags of `metricsfm run`, split as a shell would
  bool evaluates() const { return !reference.empty() || !reference_poses.empty(); }
};

struct ManifestProblem {
  int row = 0;            // 0: the file as a whole (no header, unreadable)
  std::string column;     // "" when the problem is the row's
  std::string message;
  std::string Text() const;  // "row 4, images: no such folder /data/x"
};

struct Manifest {
  std::vector<BatchScene> scenes;
  std::vector<ManifestProblem> problems;  // every problem found, in row order; empty = usable
};

// Returns "" when `options` are flags `metricsfm run` accepts, else what is wrong with them.
using RunOptionsCheck = std::function<std::string(const std::vector<std::string>& options)>;

// Parses a manifest (RFC 4180 CSV: a header row, quoted fields may hold commas, quotes and line
// breaks) and checks every row: a safe, unique id, one of images/video, the files it names exist,
// options that `check_options` accepts and that do not set what the batch sets per scene
// (--workspace, --images, --video). Rows that are empty are skipped. Never throws for the content.
Manifest ParseManifest(const std::string& text, const std::filesystem::path& base_dir,
                       const RunOptionsCheck& check_options);

// Splits an options cell as a POSIX shell splits words (single and double quotes, backslash);
// false with `error` set for an unterminated quote.
bool SplitOptions(const std::string& cell, std::vector<std::string>& words, std::string& error);

// A scene id that is safe as a folder name on every system: 1-100 of [A-Za-z0-9._-], not "." or
// "..", not starting with "-" or ".".
bool IsSafeSceneId(const std::string& id);

enum class SceneState { kQueued, kRunning, kDone, kRefused, kFailed };
std::string SceneStateName(SceneState s);  // "queued", "running", "done", "refused", "failed"

// What one scene's workspace says about it.
struct SceneStatus {
  std::string id;
  SceneState state = SceneState::kQueued;
  int exit_code = -1;          // of the scene's last finished attempt; -1 when none finished
  std::string reason;          // refused/failed: the error line; running: the last log line
  std::string last_log_line;
  int attempts = 0;
  double seconds = 0;          // of the last finished attempt
  std::string started, finished;  // ISO 8601, UTC
  std::string job;             // "slurm 1234_2" or "local"
  std::string host;
  // From WS/report.json and WS/eval/eval.json; NaN where absent.
  double scale, scale_sigma, scale_lo95, scale_hi95;
  double scale_error_pct, gravity_error_deg, f1_5cm;
  SceneStatus();
};

// DIR/summary.json's document (DIR/summary.html's page: RenderBatchSummary in report.hpp).
std::string BatchSummaryJson(const std::vector<SceneStatus>& scenes, const std::string& generated);
// The table `metricsfm batch --status` prints.
std::string BatchStatusTable(const std::vector<SceneStatus>& scenes);

}  // namespace metricsfm
