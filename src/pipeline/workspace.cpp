#include "metricsfm/pipeline/workspace.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "metricsfm/error.hpp"
#include "metricsfm/internal/json.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/peak_memory.hpp"
#include "metricsfm/pipeline/artifacts.hpp"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace metricsfm {

const std::vector<std::string>& PipelineStages() {
  static const std::vector<std::string> stages = {"video", "ingest", "features", "matching", "mapping",
                                                  "dense", "align",  "scale",    "measure", "evaluate", "mesh"};
  return stages;
}

std::string Fingerprint(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string FileFingerprint(const fs::path& file) {
  if (!fs::exists(file)) return "";
  return Fingerprint(ReadFileToString(file));
}

Workspace::Workspace(fs::path root) : root_(std::move(root)) {
  std::error_code ec;
  fs::create_directories(root_, ec);
  if (ec || !fs::is_directory(root_)) ThrowBadInput(root_.string(), "", "cannot create the workspace folder");
}

bool Workspace::StageDone(const std::string& stage, const std::string& fingerprint) const {
  return !fingerprint.empty() && StageFingerprint(stage) == fingerprint;
}

std::string Workspace::StageFingerprint(const std::string& stage) const {
  const fs::path p = state_dir() / (stage + ".json");
  if (!fs::exists(p)) return "";
  return json_util::ReadJsonFile(p).value("fingerprint", "");
}

void Workspace::MarkStageDone(const std::string& stage, const std::string& fingerprint) {
  json_util::WriteJsonFile(state_dir() / (stage + ".json"), ordered_json{{"stage", stage}, {"fingerprint", fingerprint}}, 2);
}

void Workspace::ClearStage(const std::string& stage) {
  const auto& all = PipelineStages();
  auto it = std::find(all.begin(), all.end(), stage);
  if (it == all.end()) throw Error(ErrorKind::kInternal, "unknown stage '" + stage + "'");
  std::error_code ec;
  for (; it != all.end(); ++it) fs::remove(state_dir() / (*it + ".json"), ec);
}

namespace {

// report.json: {"stages": {stage: figures}, "warnings": [...], "options": {stage: {...}},
// "stage_warnings": {stage: [...]}}; the flat "warnings" list follows the stages' order.
ordered_json ReadReport(const fs::path& file) {
  ordered_json j = json_util::ReadJsonFileOrEmpty(file);
  if (!j.is_object()) ThrowBadInput(file.string(), "", "expected a JSON object");
  if (!j.contains("stages")) j["stages"] = ordered_json::object();
  return j;
}

void RebuildWarnings(ordered_json& j) {
  ordered_json flat = ordered_json::array();
  if (j.contains("stage_warnings"))
    for (const auto& [stage, list] : j["stage_warnings"].items())
      for (const auto& w : list) flat.push_back(w);
  j["warnings"] = flat;
}

ordered_json OptionsJson(const OptionList& options) {
  ordered_json o = ordered_json::object();
  for (const auto& it : options.items()) std::visit([&](const auto& v) { o[it.name] = v; }, it.value);
  return o;
}

}  // namespace

void Workspace::RecordStage(const std::string& stage, const std::vector<std::pair<std::string, double>>& figures,
                            const OptionList& options, const std::vector<std::string>& warnings) {
  ordered_json j = ReadReport(report());
  ordered_json s = ordered_json::object();
  for (const auto& [k, v] : figures) s[k] = v;
  // The window began when the previous stage was recorded (or the program started).
  s["peak_memory_mb"] = PeakMemoryMb();
  ResetPeakMemory();
  j["stages"][stage] = s;
  if (!options.empty()) j["options"][stage] = OptionsJson(options);
  j["stage_warnings"][stage] = warnings;
  RebuildWarnings(j);
  json_util::WriteJsonFile(report(), j, 2);
}

void Workspace::RecordResumed(const std::string& stage) {
  ordered_json j = ReadReport(report());
  j["stages"][stage]["resumed"] = 1;
  ResetPeakMemory();  // a resumed stage's window is not the next stage's
  if (!j.contains("warnings")) RebuildWarnings(j);
  json_util::WriteJsonFile(report(), j, 2);
}

void Workspace::SetWarnings(const std::string& stage, const std::vector<std::string>& warnings) {
  ordered_json j = ReadReport(report());
  j["stage_warnings"][stage] = warnings;
  RebuildWarnings(j);
  json_util::WriteJsonFile(report(), j, 2);
}

fs::path Workspace::ImageFolder() const {
  if (!fs::exists(ingest_list())) return {};
  const IngestList list = ReadIngestList(ingest_list());
  return list.staged ? images() : list.folder;
}

}  // namespace metricsfm
