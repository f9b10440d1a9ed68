// One scene of a batch: its task holds the workspace lock, runs the scene's commands and
// records how they ended, so that every state can be read back from the workspace alone.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>

#include "batch_steps.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "metricsfm/pipeline/workspace.hpp"
#include "metricsfm/pipeline/workspace_lease.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

using batch_internal::PlannedScene;
using batch_internal::TaskRecord;

// A status probe holds the lock for a moment: retry for a few seconds before calling the
// workspace busy.
std::unique_ptr<WorkspaceLease> TakeLease(const fs::path& root) {
  for (int attempt = 0;; ++attempt) {
    try {
      return std::make_unique<WorkspaceLease>(root);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kBusy || attempt >= 30) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

std::string JobName() {
  const char* job = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (job && task) return std::string("slurm ") + job + "_" + task;
  if (const char* plain = std::getenv("SLURM_JOB_ID")) return std::string("slurm ") + plain;
  return "local";
}

// The message of a metricsfm error line ("metricsfm: scale undetermined: ..." -> "scale undetermined: ...").
std::string ErrorMessage(const std::string& line) {
  static const std::string kPrefix = "metricsfm: ";
  return line.rfind(kPrefix, 0) == 0 ? line.substr(kPrefix.size()) : "";
}

// Runs the commands in order, stopping at the first that fails; fills the record's outcome.
void RunCommands(const PlannedScene& p, const fs::path& program, int threads, int lock_fd, const Workspace& ws,
                 TaskRecord& record) {
  const std::vector<std::string> env{std::string(WorkspaceLease::kLockFdEnv) + "=" + std::to_string(lock_fd)};
  record.exit_code = 0;
  for (const auto& command : p.commands) {
    std::vector<std::string> argv{program.string()};
    bool own_threads = false;  // the row's options set --threads: theirs wins
    for (const auto& w : command) own_threads = own_threads || w == "--threads" || w == "-j" || w.rfind("--threads=", 0) == 0;
    if (threads > 0 && !own_threads) argv.insert(argv.end(), {"--threads", std::to_string(threads)});
    argv.insert(argv.end(), command.begin(), command.end());
    std::string last, error;
    {
      std::FILE* log = std::fopen(ws.batch_log().c_str(), "a");
      if (log) {
        std::string line = "# " + batch_internal::UtcNow() + " metricsfm";
        for (std::size_t i = 1; i < argv.size(); ++i) line += " " + argv[i];
        std::fprintf(log, "%s\n", line.c_str());
        std::fclose(log);
      }
    }
    const int rc = RunProcess(argv, ws.batch_log(), [&](const std::string& line) {
      last = line;
      if (const std::string m = ErrorMessage(line); !m.empty()) error = m;
    }, env);
    record.last_log_line = last;
    if (rc != 0) {
      record.exit_code = rc;
      record.reason = !error.empty() ? error : command.front() + " ended with exit code " + std::to_string(rc);
      return;
    }
  }
}

}  // namespace

int RunBatchScene(const fs::path& out, const std::string& id, int threads) {
  const BatchFolder folder(out);
  const batch_internal::Plan plan = batch_internal::ReadPlan(folder);
  const PlannedScene* planned = nullptr;
  for (const auto& p : plan.scenes)
    if (p.scene.id == id) planned = &p;
  if (!planned) ThrowBadInput(folder.plan().string(), "scenes", "no scene '" + id + "' in the batch");
  const fs::path root = folder.scene(id);
  auto lease = TakeLease(root);
  Workspace ws(root);
  TaskRecord record = batch_internal::ReadTaskRecord(ws.batch_task());
  if (record.state == "finished" && record.exit_code == 0 && record.digest == planned->digest) {
    std::printf("batch: %s is done (same inputs and options): left as it is\n", id.c_str());
    return 0;
  }
  const fs::path program = plan.program.empty() ? batch_internal::ThisProgram() : plan.program;
  record = TaskRecord{record.state, planned->digest, -1, "", "", batch_internal::UtcNow(), "", JobName(),
                      batch_internal::HostName(), record.attempts + 1, 0};
  record.state = "running";
  batch_internal::WriteTaskRecord(ws.batch_task(), record);

  const auto start = std::chrono::steady_clock::now();
  try {
    RunCommands(*planned, program, threads, lease->InheritableFd(), ws, record);
  } catch (const Error& e) {
    record.exit_code = ExitCode(e.kind());
    record.reason = e.what();
  } catch (const std::exception& e) {
    record.exit_code = ExitCode(ErrorKind::kInternal);
    record.reason = std::string("internal error: ") + e.what();
  }
  record.state = "finished";
  record.finished = batch_internal::UtcNow();
  record.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  batch_internal::WriteTaskRecord(ws.batch_task(), record);
  lease.reset();  // before the summary, which reads a held lock as a running scene
  std::printf("batch: %s %s (exit %d, %.0f s)%s%s\n", id.c_str(),
              record.exit_code == 0 ? "done" : record.exit_code == 5 ? "refused" : "failed", record.exit_code,
              record.seconds, record.reason.empty() ? "" : ": ", record.reason.c_str());
  try {
    WriteBatchSummary(out, ReadBatchStatus(out));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "batch: the summary was not rewritten: %s\n", e.what());
  }
  return record.exit_code;
}

}  // namespace metricsfm
