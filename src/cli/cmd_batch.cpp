// batch: many scenes from a manifest, on this machine or a Slurm cluster; --status reads them back.
#include <cstdio>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/pipeline/batch.hpp"

namespace fs = std::filesystem;

namespace metricsfm::cli {
namespace {

struct BatchCommand {
  BatchOptions batch;
  std::string engine = "local";
  std::string status;     // --status DIR
  std::string run_scene;  // --run-scene ID: one task, as the engines start it
};

void PrintStatus(const fs::path& out) {
  const std::vector<SceneStatus> scenes = ReadBatchStatus(out);
  WriteBatchSummary(out, scenes);
  std::printf("%s", BatchStatusTable(scenes).c_str());
  std::printf("batch: %s, %s\n", BatchFolder(out).summary_json().c_str(), BatchFolder(out).summary_html().c_str());
}

// Every problem of the manifest in one error: its first line says how many, one indented line each.
void CheckManifest(const BatchOptions& o) {
  const Manifest m = LoadManifest(o.manifest, o.check_options);
  if (m.problems.empty()) return;
  std::string text = std::to_string(m.problems.size()) + " problem(s), nothing was started:";
  for (const auto& p : m.problems) text += "\n  " + p.Text();
  ThrowBadInput(o.manifest.string(), "", text);
}

void Submit(BatchCommand& c, const GlobalOptions& g) {
  BatchOptions& o = c.batch;
  o.engine = ParseBatchEngine(c.engine);
  o.threads = g.threads;
  o.colmap = g.colmap;
  o.verbose = g.verbose;
  o.check_options = CheckRunFlags;
  o.Check();
  CheckManifest(o);
  const BatchSummary s = RunBatch(o);
  if (o.engine == BatchEngine::kSlurm) {
    if (!s.submitted.empty() && o.slurm.dry_run)
      std::printf("batch: wrote %s (%zu scene(s)); submit it with: sbatch %s\n", s.script.c_str(), s.submitted.size(),
                  s.script.c_str());
    else if (!s.submitted.empty())
      std::printf("batch: submitted job %s: %zu array task(s), script %s; follow it with: metricsfm batch --status %s\n",
                  s.job_id.c_str(), s.submitted.size(), s.script.c_str(), fs::absolute(o.out).c_str());
    else
      std::printf("batch: nothing to submit\n");
    return;
  }
  std::printf("%s", BatchStatusTable(s.scenes).c_str());
  std::printf("batch: %s, %s\n", BatchFolder(fs::absolute(o.out)).summary_json().c_str(),
              BatchFolder(fs::absolute(o.out)).summary_html().c_str());
  std::size_t failed = 0;
  for (const auto& scene : s.scenes) failed += scene.state == SceneState::kFailed;
  if (failed > 0)
    throw Error(ErrorKind::kScenesFailed, std::to_string(failed) + " of " + std::to_string(s.scenes.size()) +
                                              " scene(s) failed (table above; each workspace's log/batch.log says why)");
}

}  // namespace

void AddBatch(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("batch", "Many scenes from a manifest (scenes.csv), here or on a Slurm cluster; --status DIR");
  auto c = std::make_shared<BatchCommand>();
  BatchOptions& o = c->batch;
  auto* manifest = cmd->add_option("--manifest", o.manifest, "scenes.csv: id,images,video,reference,reference_poses,options");
  auto* status = cmd->add_option("--status", c->status, "Print the state of every scene of a batch folder; rewrite its summary");
  auto* run_scene = cmd->add_option("--run-scene", c->run_scene, "Run one scene of --out's batch (what each task runs)");
  status->excludes(manifest)->excludes(run_scene);
  manifest->excludes(run_scene);
  cmd->add_option("--out,-o", o.out, "Batch folder: one workspace per scene, batch.json, summary.json/html");
  cmd->add_option("--engine", c->engine, "local (this machine) or slurm (one sbatch job array)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  cmd->add_option("--jobs", o.jobs, "Scenes at once (local; 0: one per two cores) or the array's limit (slurm; 0: none)")
      ->capture_default_str();
  cmd->add_option("--partition", o.slurm.partition, "Slurm partition");
  cmd->add_option("--account", o.slurm.account, "Slurm account");
  cmd->add_option("--cpus-per-task", o.slurm.cpus_per_task, "Slurm: cores per scene")->capture_default_str();
  cmd->add_option("--mem", o.slurm.memory, "Slurm: memory per scene (sbatch --mem)")->capture_default_str();
  cmd->add_option("--time", o.slurm.time_limit, "Slurm: time limit per scene (sbatch --time)")->capture_default_str();
  cmd->add_flag("--dry-run", o.slurm.dry_run, "Slurm: write the sbatch script, submit nothing");
  cmd->callback([c, &g] {
    g.Check();
    if (!c->status.empty()) return PrintStatus(c->status);
    if (c->batch.out.empty()) throw Error(ErrorKind::kUsage, "give --out DIR (or --status DIR)");
    if (!c->run_scene.empty()) {
      const int rc = RunBatchScene(c->batch.out, c->run_scene, g.threads);
      if (rc != 0) std::exit(rc);  // the scene's own exit code, so the engine sees it; its error is in its log
      return;
    }
    if (c->batch.manifest.empty()) throw Error(ErrorKind::kUsage, "give --manifest scenes.csv (or --status DIR)");
    Submit(*c, g);
  });
}

}  // namespace metricsfm::cli
