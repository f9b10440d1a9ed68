// metricsfm batch: bad manifests refused whole, the Slurm script, states read from the
// workspaces, and three generated scenes (one made to fail) run by the local pool and by a real
// one-node Slurm, with the same per-scene results, then rerun after the fix.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/pipeline/workspace_lease.hpp"
#include "support/chromium.hpp"
#include "support/cli.hpp"
#include "support/slurm.hpp"
#include "support/test_util.hpp"

namespace fs = std::filesystem;
using metricsfm::test::RunCli;

namespace metricsfm {
namespace {

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(ReadFileToString(p)); }

// "batch: submitted job 12: ..." -> "12".
std::string JobId(const std::string& out) {
  std::smatch m;
  return std::regex_search(out, m, std::regex(R"(submitted job ([0-9]+):)")) ? m[1].str() : "";
}

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::map<std::string, nlohmann::json> ScenesById(const fs::path& out) {
  std::map<std::string, nlohmann::json> by_id;
  const nlohmann::json summary = ReadJson(out / "summary.json");  // alive for the loop
  for (const auto& s : summary["scenes"]) by_id[s["id"].get<std::string>()] = s;
  return by_id;
}

TEST(BatchCli, ABadManifestListsEveryRowProblemAndStartsNothing) {
  test::TempDir tmp;
  fs::create_directories(tmp / "photos");
  Write(tmp / "scenes.csv",
        "id,images,video,reference,reference_poses,options\n"
        "a,photos,,,,--no-such-flag\n"
        "a,photos,,,,\n"
        "b,missing,,,,\n"
        "c,photos,,scan.ply,,\"--matcher sideways\"\n");
  const auto r = RunCli({"batch", "--manifest", (tmp / "scenes.csv").string(), "--out", (tmp / "out").string()});
  EXPECT_EQ(r.rc, 3) << r.out;
  EXPECT_NE(r.out.find("metricsfm: bad input: " + (tmp / "scenes.csv").string() + ": 5 problem(s), nothing was started:"),
            std::string::npos) << r.out;
  for (const char* line : {"  row 2, options: The following argument was not expected: --no-such-flag",
                           "  row 3, id: 'a' is also the id of row 2", "  row 4, images: no such folder",
                           "  row 5, reference: no such file", "  row 5, options: --matcher: sideways not in"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  EXPECT_FALSE(fs::exists(tmp / "out"));

  // A user's own folder as --out is refused, and nothing in it is touched.
  Write(tmp / "scenes_ok.csv", "id,images\nroom,photos\n");
  Write(tmp / "mine" / "summary.html", "my own page");
  const auto mine = RunCli({"batch", "--manifest", (tmp / "scenes_ok.csv").string(), "--out", (tmp / "mine").string()});
  EXPECT_EQ(mine.rc, 3) << mine.out;
  EXPECT_NE(mine.out.find("not a batch folder"), std::string::npos) << mine.out;
  EXPECT_EQ(ReadFileToString(tmp / "mine" / "summary.html"), "my own page");
  EXPECT_FALSE(fs::exists(tmp / "mine" / "batch.json"));
}

TEST(BatchCli, SlurmDryRunWritesOneArrayScriptAndStatusReadsLocks) {
  test::TempDir tmp;
  for (const char* s : {"a", "b", "c"}) fs::create_directories(tmp / s);
  Write(tmp / "scenes.csv", "id,images\nroom-a,a\nroom-b,b\nroom-c,c\n");
  const fs::path out = tmp / "out";
  const auto r = RunCli({"batch", "--manifest", (tmp / "scenes.csv").string(), "--out", out.string(), "--engine", "slurm",
                         "--dry-run", "--jobs", "2", "--cpus-per-task", "3", "--mem", "2G", "--time", "00:30:00",
                         "--partition", "gpu", "--account", "lab7"});
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string script = ReadFileToString(out / "batch.sbatch");
  for (const std::string& line : std::vector<std::string>{"#SBATCH --array=0-2%2", "#SBATCH --cpus-per-task=3", "#SBATCH --mem=2G",
                                 "#SBATCH --time=00:30:00", "#SBATCH --partition=gpu", "#SBATCH --account=lab7",
                                 "#SBATCH --output=" + (out / "slurm" / "%A_%a.out").string(), "scenes=( room-a room-b room-c )",
                                 "--threads \"${SLURM_CPUS_PER_TASK:-1}\" batch --run-scene \"${scenes[$SLURM_ARRAY_TASK_ID]}\""})
    EXPECT_NE(script.find(line), std::string::npos) << line << "\n" << script;
  EXPECT_EQ(ReadJson(out / "batch.json")["scenes"].size(), 3u);

  // While a process holds a scene's lock the scene is running; a record left "running" with no
  // lock is a task that died.
  {
    const WorkspaceLease lease(out / "room-b");
    const auto status = RunCli({"batch", "--status", out.string()});
    ASSERT_EQ(status.rc, 0) << status.out;
    const auto by_id = ScenesById(out);
    EXPECT_EQ(by_id.at("room-a")["status"], "queued");
    EXPECT_EQ(by_id.at("room-b")["status"], "running");
  }
  Write(out / "room-c" / "batch_task.json", R"({"state": "running", "attempts": 1, "digest": "x"})");
  ASSERT_EQ(RunCli({"batch", "--status", out.string()}).rc, 0);
  const auto by_id = ScenesById(out);
  EXPECT_EQ(by_id.at("room-b")["status"], "queued");
  EXPECT_EQ(by_id.at("room-c")["status"], "failed");
  EXPECT_NE(by_id.at("room-c")["reason"].get<std::string>().find("interrupted"), std::string::npos);
  EXPECT_EQ(RunCli({"batch", "--status", (tmp / "a").string()}).rc, 3);  // not a batch folder
}

// Three small generated rooms; "hall" at first holds one photo of its room, so it fails.
class BatchRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    for (const auto& [name, seed] : {std::pair{"kitchen", "1"}, std::pair{"office", "4"}, std::pair{"hall", "5"}}) {
      const auto r = RunCli({"-q", "synth", "--out", (dir_->path() / "gen" / name).string(), "--seed", seed, "--preset", "demo",
                             "--images", "20", "--width", "480", "--height", "360"});
      ASSERT_EQ(r.rc, 0) << r.out;
    }
    fs::create_directories(dir_->path() / "hall");
    fs::copy_file(dir_->path() / "gen" / "hall" / "images" / "img_0000.jpg", dir_->path() / "hall" / "img_0000.jpg");
    Write(dir_->path() / "scenes.csv",
          "id,images,video,reference,reference_poses,options,notes\n"
          "kitchen,gen/kitchen/images,,gen/kitchen/scan.ply,gen/kitchen/truth.json,,\n"
          "office,gen/office/images,,gen/office/scan.ply,,--region US,scan only\n"
          "hall,hall,,,gen/hall/truth.json,,\"one photo copied, the rest forgotten\"\n");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static void FixTheHall() {
    for (const auto& e : fs::directory_iterator(dir_->path() / "gen" / "hall" / "images"))
      fs::copy_file(e.path(), dir_->path() / "hall" / e.path().filename(), fs::copy_options::overwrite_existing);
  }
  static std::vector<std::string> Batch(const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> args{"--threads", "1", "batch", "--manifest", (dir_->path() / "scenes.csv").string(),
                                  "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  static test::TempDir* dir_;
};
test::TempDir* BatchRun::dir_ = nullptr;

void ExpectFirstPass(const fs::path& out) {
  const auto by_id = ScenesById(out);
  EXPECT_EQ(by_id.at("kitchen")["status"], "done");
  EXPECT_EQ(by_id.at("office")["status"], "done");
  EXPECT_GT(by_id.at("kitchen")["scale"].get<double>(), 0);
  EXPECT_TRUE(by_id.at("kitchen")["scale_error_pct"].is_number());  // evaluated against its scan and poses
  EXPECT_TRUE(by_id.at("kitchen")["f1_5cm"].is_number());
  EXPECT_EQ(by_id.at("hall")["status"], "failed");
  EXPECT_EQ(by_id.at("hall")["exit_code"], 3);
  EXPECT_NE(by_id.at("hall")["reason"].get<std::string>().find("only one readable image"), std::string::npos)
      << by_id.at("hall")["reason"];
}

// Polls --status until a scene is running (true) or 60 s pass; then renders summary.html in
// headless Chromium to `png` (under the suite's folder) when one is named and Chromium exists.
bool SawRunning(const fs::path& out, const std::string& png) {
  for (int i = 0; i < 300; ++i) {
    const auto status = RunCli({"batch", "--status", out.string()});
    if (status.out.find(" running ") != std::string::npos) {
      std::printf("--status while the array runs:\n%s", status.out.c_str());
      if (!png.empty() && !test::Chromium().empty()) {
        std::string dom;
        EXPECT_TRUE(test::RenderInChromium(out / "summary.html", out.parent_path() / png, dom));
        EXPECT_NE(dom.find("data-status=\"running\""), std::string::npos);
        EXPECT_NE(dom.find("<circle"), std::string::npos);  // the done scenes' scale errors are plotted
      }
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return false;
}

// Every figure of every scene the same, whichever engine ran it.
void ExpectSameResults(const fs::path& a, const fs::path& b) {
  const auto sa = ScenesById(a), sb = ScenesById(b);
  for (const char* id : {"kitchen", "office", "hall"})
    for (const char* key : {"status", "exit_code", "scale", "scale_sigma", "scale_lo95", "scale_hi95", "scale_error_pct",
                            "gravity_error_deg", "f1_5cm"})
      EXPECT_EQ(sa.at(id)[key], sb.at(id)[key]) << id << " " << key;
}

TEST_F(BatchRun, LocalPoolAndSlurmGiveTheSameScenesAndARerunFinishesOnlyTheFixedOne) {
  const fs::path local = dir_->path() / "local", slurm_out = dir_->path() / "slurm";
  const auto first = RunCli(Batch(local, {"--engine", "local", "--jobs", "2"}));
  std::printf("%s", first.out.c_str());
  EXPECT_EQ(first.rc, 9) << "one scene failed";
  ExpectFirstPass(local);

  test::LocalSlurm slurm;
  std::string why;
  if (!slurm.Start(dir_->path() / "slurm-cluster", why)) {
    if (test::RunningInCi()) FAIL() << "a local Slurm did not start under CI=true: " << why;
    GTEST_SKIP() << "Slurm cannot start here, the Slurm half is skipped: " << why;
  }
  const auto submitted = RunCli(Batch(slurm_out, {"--engine", "slurm", "--cpus-per-task", "1", "--mem", "1G"}));
  ASSERT_EQ(submitted.rc, 0) << submitted.out;
  std::printf("%s", submitted.out.c_str());
  const std::string job = JobId(submitted.out);
  ASSERT_FALSE(job.empty()) << submitted.out;
  // --status while the tasks run: what a user watching the cluster sees.
  EXPECT_TRUE(SawRunning(slurm_out, "")) << "no scene was ever seen running";
  ASSERT_TRUE(slurm.WaitForJob(job, 900)) << slurm.JobStates(job);
  const std::string states = slurm.JobStates(job);
  std::printf("slurm job %s:\n%s", job.c_str(), states.c_str());
  EXPECT_NE(states.find(job + "_0 COMPLETED 0:0"), std::string::npos) << states;
  EXPECT_NE(states.find(job + "_1 COMPLETED 0:0"), std::string::npos) << states;
  EXPECT_NE(states.find(job + "_2 FAILED 3:0"), std::string::npos) << states;
  const auto table = RunCli({"batch", "--status", slurm_out.string()});
  std::printf("%s", table.out.c_str());
  ExpectFirstPass(slurm_out);
  ExpectSameResults(local, slurm_out);

  // The fix, and the rerun: only the hall runs; the finished scenes are not touched.
  FixTheHall();
  const auto kitchen_record = ReadFileToString(slurm_out / "kitchen" / "batch_task.json");
  const auto kitchen_cloud_time = fs::last_write_time(slurm_out / "kitchen" / "dense" / "fused.ply");
  const auto rerun = RunCli(Batch(slurm_out, {"--engine", "slurm", "--cpus-per-task", "1", "--mem", "1G"}));
  ASSERT_EQ(rerun.rc, 0) << rerun.out;
  EXPECT_NE(rerun.out.find("kitchen is done (same inputs and options): skipped"), std::string::npos) << rerun.out;
  EXPECT_NE(rerun.out.find("office is done (same inputs and options): skipped"), std::string::npos) << rerun.out;
  EXPECT_NE(ReadFileToString(slurm_out / "batch.sbatch").find("scenes=( hall )"), std::string::npos);
  const std::string job2 = JobId(rerun.out);
  EXPECT_TRUE(SawRunning(slurm_out, "status_running.png")) << "the hall was never seen running";
  ASSERT_TRUE(slurm.WaitForJob(job2, 900)) << slurm.JobStates(job2);
  std::printf("slurm job %s (the rerun):\n%s", job2.c_str(), slurm.JobStates(job2).c_str());
  EXPECT_NE(slurm.JobStates(job2).find(job2 + "_0 COMPLETED 0:0"), std::string::npos);
  ASSERT_EQ(RunCli({"batch", "--status", slurm_out.string()}).rc, 0);
  const auto after = ScenesById(slurm_out);
  EXPECT_EQ(after.at("hall")["status"], "done");
  EXPECT_EQ(after.at("hall")["attempts"], 2);
  EXPECT_EQ(ReadFileToString(slurm_out / "kitchen" / "batch_task.json"), kitchen_record);
  EXPECT_EQ(fs::last_write_time(slurm_out / "kitchen" / "dense" / "fused.ply"), kitchen_cloud_time);

  const auto local_rerun = RunCli(Batch(local, {"--engine", "local", "--jobs", "2"}));
  EXPECT_EQ(local_rerun.rc, 0) << local_rerun.out;
  std::printf("%s", local_rerun.out.c_str());
  ExpectSameResults(local, slurm_out);
}

}  // namespace
}  // namespace metricsfm
