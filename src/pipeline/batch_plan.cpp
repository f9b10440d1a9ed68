// The batch folder's plan (OUT/batch.json) and each scene's task record (WS/batch_task.json).
#include <unistd.h>

#include <ctime>

#include "batch_steps.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/internal/json.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/version.hpp"
#include "metricsfm/pipeline/workspace.hpp"

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace metricsfm {

namespace batch_internal {
namespace {

json SceneToJson(const PlannedScene& p) {
  const BatchScene& s = p.scene;
  return json{{"id", s.id},         {"row", s.row},
              {"images", s.images.string()},         {"video", s.video.string()},
              {"reference", s.reference.string()},   {"reference_poses", s.reference_poses.string()},
              {"options", s.options}, {"digest", p.digest}, {"commands", p.commands}};
}

PlannedScene SceneFromJson(const json& j, const fs::path& file) {
  PlannedScene p;
  try {
    p.scene.id = j.at("id").get<std::string>();
    p.scene.row = j.at("row").get<int>();
    p.scene.images = j.at("images").get<std::string>();
    p.scene.video = j.at("video").get<std::string>();
    p.scene.reference = j.at("reference").get<std::string>();
    p.scene.reference_poses = j.at("reference_poses").get<std::string>();
    p.scene.options = j.at("options").get<std::vector<std::string>>();
    p.digest = j.at("digest").get<std::string>();
    p.commands = j.at("commands").get<std::vector<std::vector<std::string>>>();
  } catch (const json::exception& e) {
    ThrowBadInput(file.string(), "scenes", std::string("not a metricsfm batch plan: ") + e.what());
  }
  return p;
}

}  // namespace

std::vector<std::vector<std::string>> SceneCommands(const BatchScene& s, const fs::path& workspace, const BatchOptions& o) {
  auto has = [&](const char* flag) {
    for (const auto& w : s.options)
      if (w == flag || w.rfind(std::string(flag) + "=", 0) == 0) return true;
    return false;
  };
  std::vector<std::string> global;
  if (!o.colmap.empty() && !has("--colmap")) global.insert(global.end(), {"--colmap", o.colmap});
  if (o.verbose) global.push_back("--verbose");
  std::vector<std::string> run = global;
  run.insert(run.end(), {"run", "--workspace", workspace.string()});
  if (!s.images.empty()) run.insert(run.end(), {"--images", s.images.string()});
  if (!s.video.empty()) run.insert(run.end(), {"--video", s.video.string()});
  run.insert(run.end(), s.options.begin(), s.options.end());
  std::vector<std::vector<std::string>> commands{run};
  if (s.evaluates()) {
    std::vector<std::string> eval = global;
    eval.insert(eval.end(), {"evaluate", "--workspace", workspace.string()});
    if (!s.reference.empty()) eval.insert(eval.end(), {"--reference", s.reference.string()});
    if (!s.reference_poses.empty()) eval.insert(eval.end(), {"--reference-poses", s.reference_poses.string()});
    commands.push_back(eval);
  }
  return commands;
}

std::string SceneDigest(const BatchScene& s) {
  std::string text = std::string("metricsfm ") + kVersion + "\n" + s.images.string() + "\n" + s.video.string() + "\n" +
                     s.reference.string() + "\n" + s.reference_poses.string() + "\n";
  for (const auto& o : s.options) text += o + "\n";
  return Fingerprint(text);
}

void WritePlan(const BatchFolder& folder, const Plan& plan) {
  json scenes = json::array();
  for (const auto& p : plan.scenes) scenes.push_back(SceneToJson(p));
  json j{{"metricsfm", kVersion}, {"manifest", plan.manifest.string()}, {"program", plan.program.string()},
         {"scenes", scenes}};
  json_util::WriteJsonFile(folder.plan(), j, 2);
}

Plan ReadPlan(const BatchFolder& folder) {
  std::error_code ec;
  if (!fs::is_regular_file(folder.plan(), ec))
    ThrowBadInput(folder.root().string(), "", "not a batch folder (no batch.json): give the --out of a metricsfm batch");
  const json j = json_util::ReadJsonFile(folder.plan());
  Plan plan;
  if (!j.is_object() || !j.contains("scenes") || !j["scenes"].is_array())
    ThrowBadInput(folder.plan().string(), "scenes", "not a metricsfm batch plan");
  plan.manifest = j.value("manifest", "");
  plan.program = j.value("program", "");
  for (const auto& s : j["scenes"]) plan.scenes.push_back(SceneFromJson(s, folder.plan()));
  return plan;
}

TaskRecord ReadTaskRecord(const fs::path& file) {
  TaskRecord r;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return r;
  try {
    const json j = json_util::ReadJsonFile(file);
    r.state = j.value("state", "");
    r.digest = j.value("digest", "");
    r.exit_code = j.value("exit_code", -1);
    r.reason = j.value("reason", "");
    r.last_log_line = j.value("last_log_line", "");
    r.started = j.value("started", "");
    r.finished = j.value("finished", "");
    r.job = j.value("job", "");
    r.host = j.value("host", "");
    r.attempts = j.value("attempts", 0);
    r.seconds = j.value("seconds", 0.0);
  } catch (const std::exception&) {
    return TaskRecord{};  // a record we cannot read counts as none: the scene runs again
  }
  return r;
}

void WriteTaskRecord(const fs::path& file, const TaskRecord& r) {
  json j{{"state", r.state},       {"digest", r.digest},     {"exit_code", r.exit_code},
         {"reason", r.reason},     {"last_log_line", r.last_log_line},
         {"attempts", r.attempts}, {"started", r.started},   {"finished", r.finished},
         {"seconds", r.seconds},   {"job", r.job},           {"host", r.host}};
  json_util::WriteJsonFile(file, j, 2);
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string HostName() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

fs::path ThisProgram() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error(ErrorKind::kInternal, "cannot find this program's path (/proc/self/exe): " + ec.message());
  return self;
}

}  // namespace batch_internal

Manifest LoadManifest(const fs::path& manifest, const RunOptionsCheck& check_options) {
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) ThrowBadInput(manifest.string(), "", "no such manifest file");
  const std::string text = ReadFileToString(manifest);
  return ParseManifest(text, fs::absolute(manifest).parent_path(), check_options);
}

}  // namespace metricsfm
