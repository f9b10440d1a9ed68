#include "metricsfm/io/workspace.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace metricsfm {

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

Workspace::Workspace(fs::path root) : root_(std::move(root)) {
  std::error_code ec;
  fs::create_directories(root_, ec);
  if (ec || !fs::is_directory(root_)) ThrowBadInput(root_.string(), "", "cannot create the workspace folder");
}

namespace {

ordered_json ReadJson(const fs::path& p) {
  if (!fs::exists(p)) return ordered_json::object();
  std::ifstream in(p);
  try {
    return ordered_json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    ThrowBadInput(p.string(), "", std::string("not valid JSON: ") + e.what());
  }
}

void WriteJson(const fs::path& p, const ordered_json& j) {
  WriteFileAtomically(p, [&](std::ofstream& out) { out << j.dump(2) << "\n"; }, false);
}

}  // namespace

bool Workspace::StageDone(const std::string& stage, const std::string& fingerprint) const {
  const fs::path p = root_ / "state" / (stage + ".json");
  if (!fs::exists(p)) return false;
  const auto j = ReadJson(p);
  return j.value("fingerprint", "") == fingerprint;
}

void Workspace::MarkStageDone(const std::string& stage, const std::string& fingerprint) {
  WriteJson(root_ / "state" / (stage + ".json"), {{"stage", stage}, {"fingerprint", fingerprint}});
}

void Workspace::ClearStage(const std::string& stage) {
  std::error_code ec;
  fs::remove(root_ / "state" / (stage + ".json"), ec);
}

void Workspace::RecordStage(const std::string& stage, const std::vector<std::pair<std::string, double>>& figures) {
  ordered_json j = ReadJson(report());
  ordered_json s = ordered_json::object();
  for (const auto& [k, v] : figures) s[k] = v;
  j["stages"][stage] = s;
  if (!j.contains("warnings")) j["warnings"] = ordered_json::array();
  WriteJson(report(), j);
}

void Workspace::AddWarning(const std::string& warning) {
  ordered_json j = ReadJson(report());
  if (!j.contains("stages")) j["stages"] = ordered_json::object();
  j["warnings"].push_back(warning);
  WriteJson(report(), j);
}

std::filesystem::path Workspace::ImageFolder() const {
  if (!std::filesystem::exists(ingest_list())) return {};
  std::ifstream f(ingest_list());
  try {
    return nlohmann::json::parse(f).at("folder").get<std::string>();
  } catch (const nlohmann::json::exception&) {
    ThrowBadInput(ingest_list().string(), "", "no \"folder\" entry: run the sparse stage again");
  }
}

}  // namespace metricsfm
