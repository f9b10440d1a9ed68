// metricsfm batch: the plan written, the scenes to run marked queued, and the work handed to an
// engine: a pool of tasks on this machine, or one Slurm job array.
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <regex>
#include <thread>

#include "batch_steps.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/options.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "metricsfm/pipeline/workspace.hpp"
#include "metricsfm/pipeline/workspace_lease.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/threads.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

using batch_internal::Plan;
using batch_internal::TaskRecord;

// The task of one scene as an engine starts it: this program, `batch --run-scene`.
std::vector<std::string> TaskCommand(const fs::path& program, const fs::path& out, const std::string& id,
                                     const std::string& threads) {
  return {program.string(), "--threads", threads, "batch", "--run-scene", id, "--out", out.string()};
}

// Marks a scene queued in its workspace, unless it is done with the same inputs (skipped) or a
// task holds its lock now (busy). Returns "submit", "skip" or "busy".
std::string Queue(const BatchFolder& folder, const batch_internal::PlannedScene& p) {
  std::unique_ptr<WorkspaceLease> lease;
  try {
    lease = std::make_unique<WorkspaceLease>(folder.scene(p.scene.id));
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::kBusy) return "busy";
    throw;
  }
  const Workspace ws(folder.scene(p.scene.id));
  TaskRecord r = batch_internal::ReadTaskRecord(ws.batch_task());
  if (r.state == "finished" && r.exit_code == 0 && r.digest == p.digest) return "skip";
  r.state = "queued";
  batch_internal::WriteTaskRecord(ws.batch_task(), r);
  return "submit";
}

void RunLocal(const BatchOptions& o, const Plan& plan, const std::vector<std::string>& ids) {
  const int jobs = o.jobs > 0 ? o.jobs : std::max(1, EffectiveThreads(0) / 2);
  const int threads = o.threads > 0 ? o.threads : std::max(1, EffectiveThreads(0) / jobs);
  std::printf("batch: %zu scene(s), %d at a time, %d thread(s) each\n", ids.size(), jobs, threads);
  std::atomic<std::size_t> next{0};
  std::mutex print;
  Progress progress("batch", ids.size());
  std::vector<std::thread> workers;
  std::exception_ptr failure;
  for (int w = 0; w < std::min<int>(jobs, static_cast<int>(ids.size())); ++w)
    workers.emplace_back([&] {
      try {
        for (std::size_t i; (i = next++) < ids.size();) {
          std::string last;
          const int rc = RunProcess(TaskCommand(plan.program, o.out, ids[i], std::to_string(threads)), {},
                                    [&](const std::string& line) { last = line; });
          std::lock_guard<std::mutex> lock(print);
          std::printf("%s\n", last.empty() ? ("batch: " + ids[i] + " ended with exit code " + std::to_string(rc)).c_str()
                                           : last.c_str());
          std::fflush(stdout);
          progress.Advance();
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(print);
        if (!failure) failure = std::current_exception();
        next = ids.size();
      }
    });
  for (auto& t : workers) t.join();
  progress.Finish();
  if (failure) std::rethrow_exception(failure);
}

std::string SlurmScript(const BatchOptions& o, const Plan& plan, const std::vector<std::string>& ids) {
  const SlurmOptions& s = o.slurm;
  std::string array = "0-" + std::to_string(ids.size() - 1) + (o.jobs > 0 ? "%" + std::to_string(o.jobs) : "");
  const std::string out = fs::absolute(o.out).string();
  std::string t = "#!/bin/bash\n# metricsfm batch: one array task per scene (docs/batch.md). Written by metricsfm;\n"
                  "# submitting it again is safe: a finished scene is left as it is, a failed one runs again.\n";
  t += "#SBATCH --job-name=metricsfm-batch\n#SBATCH --array=" + array + "\n";
  t += "#SBATCH --cpus-per-task=" + std::to_string(s.cpus_per_task) + "\n#SBATCH --mem=" + s.memory + "\n";
  t += "#SBATCH --time=" + s.time_limit + "\n#SBATCH --output=" + (BatchFolder(out).slurm_logs() / "%A_%a.out").string() + "\n";
  t += "#SBATCH --chdir=" + out + "\n";
  if (!s.partition.empty()) t += "#SBATCH --partition=" + s.partition + "\n";
  if (!s.account.empty()) t += "#SBATCH --account=" + s.account + "\n";
  t += "scenes=(";
  for (const auto& id : ids) t += " " + id;  // ids are safe words (IsSafeSceneId)
  t += " )\n";
  const std::string threads = o.threads > 0 ? std::to_string(o.threads) : "\"${SLURM_CPUS_PER_TASK:-1}\"";
  t += "exec " + ShellQuote(plan.program.string()) + " --threads " + threads +
       " batch --run-scene \"${scenes[$SLURM_ARRAY_TASK_ID]}\" --out " + ShellQuote(out) + "\n";
  return t;
}

std::string SubmitSlurm(const BatchOptions& o, const fs::path& script) {
  std::string output, last;
  int rc = 0;
  try {
    rc = RunProcess({o.slurm.sbatch, "--parsable", script.string()}, {}, [&](const std::string& line) {
      output += line + "\n";
      last = line;
    });
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::kInterrupted) throw;
    rc = 127;
  }
  if (rc == 127 && output.find("exec failed") != std::string::npos)
    throw Error(ErrorKind::kExternalTool, o.slurm.sbatch + ": not found (install slurm-client, or run with --engine local)");
  static const std::regex kJobId(R"(^([0-9]+)(;.*)?$)");
  std::smatch m;
  if (rc != 0 || !std::regex_match(last, m, kJobId))
    throw Error(ErrorKind::kExternalTool, "sbatch " + script.string() + " failed (exit " + std::to_string(rc) + "): " + last);
  return m[1];
}

// sbatch needs a program path: PATH is searched here so that a missing sbatch is named before
// anything is written.
std::string FindProgram(const std::string& name) {
  if (name.find('/') != std::string::npos) return name;
  if (const char* path = std::getenv("PATH")) {
    std::string dirs = path;
    for (std::size_t a = 0, b; a <= dirs.size(); a = b + 1) {
      b = dirs.find(':', a);
      if (b == std::string::npos) b = dirs.size();
      const fs::path candidate = fs::path(dirs.substr(a, b - a)) / name;
      if (b > a && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
  }
  return "";
}

}  // namespace

BatchEngine ParseBatchEngine(const std::string& name) {
  if (name == "local") return BatchEngine::kLocal;
  if (name == "slurm") return BatchEngine::kSlurm;
  throw Error(ErrorKind::kUsage, "--engine must be local or slurm (got '" + name + "')");
}

void SlurmOptions::Check() const {
  CheckRange("--cpus-per-task", cpus_per_task, 1, 4096);
  static const std::regex kMemory(R"([0-9]+[KMGT]?)"), kTime(R"(([0-9]+-)?[0-9]+(:[0-9]{2}){0,2})");
  if (!std::regex_match(memory, kMemory)) throw Error(ErrorKind::kUsage, "--mem must be a size as sbatch takes it, e.g. 6G (got '" + memory + "')");
  if (!std::regex_match(time_limit, kTime))
    throw Error(ErrorKind::kUsage, "--time must be a time as sbatch takes it, e.g. 01:00:00 or 2-00:00:00 (got '" + time_limit + "')");
  for (const auto& [flag, v] : {std::pair{"--partition", partition}, std::pair{"--account", account}})
    if (v.find_first_of(" \t\n'\"\\$`;") != std::string::npos)
      throw Error(ErrorKind::kUsage, std::string(flag) + " must be one word (got '" + v + "')");
}

void BatchOptions::Check() const {
  if (manifest.empty()) throw Error(ErrorKind::kUsage, "give --manifest scenes.csv");
  if (out.empty()) throw Error(ErrorKind::kUsage, "give --out DIR (one workspace per scene goes under it)");
  CheckRange("--jobs", jobs, 0, 4096);
  CheckThreads("--threads", threads);
  slurm.Check();
}

BatchSummary RunBatch(const BatchOptions& o) {
  o.Check();
  const Manifest manifest = LoadManifest(o.manifest, o.check_options);
  if (!manifest.problems.empty())
    ThrowBadInput(o.manifest.string(), "", std::to_string(manifest.problems.size()) + " problem(s) in the manifest; nothing was started");
  BatchSummary summary;
  std::string sbatch;
  if (o.engine == BatchEngine::kSlurm && !o.slurm.dry_run && (sbatch = FindProgram(o.slurm.sbatch)).empty())
    throw Error(ErrorKind::kExternalTool, o.slurm.sbatch + ": not found on PATH (install slurm-client, or use --engine local)");

  Plan plan;
  plan.manifest = fs::absolute(o.manifest);
  plan.program = o.program.empty() ? batch_internal::ThisProgram() : fs::absolute(o.program);
  const fs::path out = fs::absolute(o.out);
  const BatchFolder folder(out);
  std::error_code ec;
  // A batch folder is one metricsfm made (its batch.json) or a new or empty one: a user's own
  // folder is never written into.
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && (fs::is_empty(out, ec) || fs::exists(folder.plan(), ec))))
    ThrowBadInput(out.string(), "", "an existing folder that is not a batch folder (no batch.json): give a new or empty --out");
  fs::create_directories(out, ec);
  if (ec) ThrowBadInput(out.string(), "", "cannot create the batch folder: " + ec.message());
  for (const auto& s : manifest.scenes)
    plan.scenes.push_back({s, batch_internal::SceneDigest(s), batch_internal::SceneCommands(s, folder.scene(s.id), o)});
  batch_internal::WritePlan(folder, plan);

  for (const auto& p : plan.scenes) {
    const std::string what = Queue(folder, p);
    (what == "submit" ? summary.submitted : what == "skip" ? summary.skipped : summary.busy).push_back(p.scene.id);
  }
  for (const auto& id : summary.skipped) std::printf("batch: %s is done (same inputs and options): skipped\n", id.c_str());
  for (const auto& id : summary.busy) std::printf("batch: %s is running now (its workspace is locked): left to that task\n", id.c_str());
  BatchOptions resolved = o;
  resolved.out = out;
  if (!summary.submitted.empty()) {
    if (o.engine == BatchEngine::kLocal) {
      RunLocal(resolved, plan, summary.submitted);
    } else {
      fs::create_directories(folder.slurm_logs());
      summary.script = folder.slurm_script();
      const std::string text = SlurmScript(resolved, plan, summary.submitted);
      WriteFileAtomically(summary.script, [&](std::ofstream& f) { f << text; }, false);
      fs::permissions(summary.script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
      if (!o.slurm.dry_run) {
        resolved.slurm.sbatch = sbatch;
        summary.job_id = SubmitSlurm(resolved, summary.script);
      }
    }
  }
  summary.scenes = ReadBatchStatus(out);
  WriteBatchSummary(out, summary.scenes);
  return summary;
}

}  // namespace metricsfm
