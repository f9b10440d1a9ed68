// Many scenes: one workspace per manifest row under a batch folder, each scene one task that runs
// `metricsfm run` (and `evaluate` when the row names a reference) in its workspace, on this
// machine (a pool of N at a time) or as a Slurm job array. metricsfm describes the work and
// hands it to the engine; the state of every scene lives in its workspace (docs/batch.md).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "metricsfm/batch.hpp"

namespace metricsfm {

// Every path of a batch folder.
class BatchFolder {
 public:
  explicit BatchFolder(std::filesystem::path root) : root_(std::move(root)) {}
  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path plan() const { return root_ / "batch.json"; }  // the scenes and their commands
  std::filesystem::path summary_json() const { return root_ / "summary.json"; }
  std::filesystem::path summary_html() const { return root_ / "summary.html"; }
  std::filesystem::path slurm_script() const { return root_ / "batch.sbatch"; }
  std::filesystem::path slurm_logs() const { return root_ / "slurm"; }  // %A_%a.out of each task
  std::filesystem::path scene(const std::string& id) const { return root_ / id; }  // its workspace

 private:
  std::filesystem::path root_;
};

enum class BatchEngine { kLocal, kSlurm };
BatchEngine ParseBatchEngine(const std::string& name);  // "local", "slurm"; kUsage otherwise

struct SlurmOptions {
  std::string partition, account;  // passed to sbatch when given
  int cpus_per_task = 2;
  std::string memory = "6G";        // sbatch --mem (the 40-image room peaks near 2 GB; docs/batch.md)
  std::string time_limit = "01:00:00";  // sbatch --time
  bool dry_run = false;             // write the script, submit nothing
  std::string sbatch = "sbatch";    // the program (PATH is searched)

  void Check() const;  // kUsage naming --cpus-per-task, --mem, --time
};

struct BatchOptions {
  std::filesystem::path manifest, out;
  BatchEngine engine = BatchEngine::kLocal;
  int jobs = 0;      // local: scenes at once (0: one per two cores); slurm: the array's limit (0: none)
  int threads = 0;   // per scene; 0: local, the cores shared among the jobs; slurm, the task's CPUs
  SlurmOptions slurm;
  std::string colmap;               // passed to every scene's commands when given
  bool verbose = false;
  std::filesystem::path program;    // the metricsfm each task runs ("" = this one)
  RunOptionsCheck check_options;    // the CLI's check of a row's options

  void Check() const;
};

struct BatchSummary {
  std::vector<SceneStatus> scenes;       // every scene of the manifest, after the engine returned
  std::vector<std::string> submitted;    // ids given to the engine this time
  std::vector<std::string> skipped;      // done with the same inputs and options: left alone
  std::vector<std::string> busy;         // a task is running in its workspace now: left alone
  std::string job_id;                    // slurm
  std::filesystem::path script;          // slurm
};

// The manifest read and checked (kBadInput naming the file when it cannot be read). Problems are
// returned, not thrown, so the caller can list them all.
Manifest LoadManifest(const std::filesystem::path& manifest, const RunOptionsCheck& check_options);

// Writes OUT/batch.json, marks the scenes to run as queued in their workspaces, and hands them to
// the engine: local runs them (returns when all ended), slurm submits one array job (returns at
// once). Throws kBadInput listing the count when the manifest has problems (LoadManifest first
// to print them), kExternalTool when sbatch fails.
BatchSummary RunBatch(const BatchOptions& options);

// One scene's task, as the engines start it (`metricsfm batch --run-scene ID --out DIR`): holds the
// scene's workspace lock for its whole run (a second task is refused, exit 8), skips a scene done
// with the same inputs, runs its commands with their output in WS/log/batch.log, records the
// outcome in WS/batch_task.json and rewrites the batch's summary. Returns the scene's exit code.
int RunBatchScene(const std::filesystem::path& out, const std::string& id, int threads);

// Every scene's state, read from OUT/batch.json and the workspaces alone (running: its workspace
// lock is held). Throws kBadInput when OUT is not a batch folder.
std::vector<SceneStatus> ReadBatchStatus(const std::filesystem::path& out);
// OUT/summary.json and OUT/summary.html from `scenes`, written atomically.
void WriteBatchSummary(const std::filesystem::path& out, const std::vector<SceneStatus>& scenes);

}  // namespace metricsfm
