// Every scene's state from the batch plan and the scenes' workspaces, and the summary files.
#include <cmath>
#include <sstream>

#include "batch_steps.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/internal/json.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/pipeline/workspace.hpp"
#include "metricsfm/pipeline/workspace_lease.hpp"
#include "metricsfm/report.hpp"

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace metricsfm {
namespace {

double Number(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

// Scale and sigma from report.json's scale stage (scale 0: undetermined), evaluate's figures
// from eval.json; a missing or unreadable file leaves its figures NaN.
void ReadFigures(const fs::path& root, SceneStatus& s) {
  const fs::path report = root / "report.json", eval = root / "eval" / "eval.json";
  try {
    const json r = json_util::ReadJsonFileOrEmpty(report);
    const json scale = r.contains("stages") && r["stages"].contains("scale") ? r["stages"]["scale"] : json();
    if (Number(scale, "scale") > 0) {
      s.scale = Number(scale, "scale");
      s.scale_sigma = Number(scale, "scale_sigma");
      s.scale_lo95 = Number(scale, "lo95");
      s.scale_hi95 = Number(scale, "hi95");
    }
  } catch (const std::exception&) {
  }
  try {
    const json e = json_util::ReadJsonFileOrEmpty(eval);
    s.scale_error_pct = Number(e, "scale_error_pct");
    s.gravity_error_deg = Number(e, "gravity_error_deg");
    if (e.contains("scores") && e["scores"].is_array())
      for (const auto& score : e["scores"])
        if (std::fabs(Number(score, "threshold_m") - 0.05) < 1e-9) s.f1_5cm = Number(score, "f1");
  } catch (const std::exception&) {
  }
}

SceneStatus ReadScene(const BatchFolder& folder, const std::string& id) {
  SceneStatus s;
  s.id = id;
  const fs::path root = folder.scene(id);
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return s;  // queued: its task has not started
  const Workspace ws(root);
  const batch_internal::TaskRecord r = batch_internal::ReadTaskRecord(ws.batch_task());
  s.attempts = r.attempts;
  s.started = r.started;
  s.finished = r.finished;
  s.job = r.job;
  s.host = r.host;
  s.last_log_line = r.last_log_line;
  if (WorkspaceLease::Held(root)) {
    s.state = SceneState::kRunning;
    s.reason = "";
  } else if (r.state == "finished") {
    s.exit_code = r.exit_code;
    s.seconds = r.seconds;
    s.reason = r.reason;
    s.state = r.exit_code == 0 ? SceneState::kDone : r.exit_code == ExitCode(ErrorKind::kScaleUndetermined) ? SceneState::kRefused
                                                                                                           : SceneState::kFailed;
  } else if (r.state == "running") {
    s.state = SceneState::kFailed;
    s.reason = "interrupted: the task ended without recording an exit code (killed, out of memory or past its time limit?)";
  }
  if (s.state == SceneState::kRunning || s.state == SceneState::kFailed) {
    // The running command's latest line, or the failed one's last: the log is the workspace's. Our
    // own "# <time> <command>" lines mark where each command starts and are passed over.
    try {
      std::istringstream log(ReadFileToString(ws.batch_log()));
      for (std::string line; std::getline(log, line);)
        if (!line.empty() && line.rfind("# ", 0) != 0) s.last_log_line = line;
    } catch (const std::exception&) {
    }
    if (s.state == SceneState::kRunning) s.reason = s.last_log_line;
  }
  ReadFigures(root, s);
  return s;
}

}  // namespace

std::vector<SceneStatus> ReadBatchStatus(const fs::path& out) {
  const BatchFolder folder(out);
  const batch_internal::Plan plan = batch_internal::ReadPlan(folder);
  std::vector<SceneStatus> scenes;
  for (const auto& p : plan.scenes) scenes.push_back(ReadScene(folder, p.scene.id));
  return scenes;
}

void WriteBatchSummary(const fs::path& out, const std::vector<SceneStatus>& scenes) {
  const BatchFolder folder(out);
  const std::string now = batch_internal::UtcNow();
  const std::string j = BatchSummaryJson(scenes, now), html = RenderBatchSummary(scenes, now);
  WriteFileAtomically(folder.summary_json(), [&](std::ofstream& f) { f << j; }, false);
  WriteFileAtomically(folder.summary_html(), [&](std::ofstream& f) { f << html; }, false);
}

}  // namespace metricsfm
