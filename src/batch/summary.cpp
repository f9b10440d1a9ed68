// The state of every scene of a batch, as JSON (DIR/summary.json) and as the table that
// `metricsfm batch --status` prints.
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "metricsfm/batch.hpp"

namespace metricsfm {
namespace {

nlohmann::ordered_json Number(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); }

std::string Fixed(double v, const char* fmt) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// One line of at most `width` characters: longer text ends in "...".
std::string Clip(const std::string& s, std::size_t width) {
  std::string one;
  for (const char c : s) one += (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
  return one.size() <= width ? one : one.substr(0, width - 3) + "...";
}

}  // namespace

SceneStatus::SceneStatus() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  scale = scale_sigma = scale_lo95 = scale_hi95 = nan;
  scale_error_pct = gravity_error_deg = f1_5cm = nan;
}

std::string SceneStateName(SceneState s) {
  switch (s) {
    case SceneState::kQueued: return "queued";
    case SceneState::kRunning: return "running";
    case SceneState::kDone: return "done";
    case SceneState::kRefused: return "refused";
    case SceneState::kFailed: return "failed";
  }
  return "unknown";
}

std::string BatchSummaryJson(const std::vector<SceneStatus>& scenes, const std::string& generated) {
  nlohmann::ordered_json j;
  j["generated"] = generated;
  std::map<std::string, int> counts;
  for (const char* name : {"queued", "running", "done", "refused", "failed"}) counts[name] = 0;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& s : scenes) {
    ++counts[SceneStateName(s.state)];
    nlohmann::ordered_json e;
    e["id"] = s.id;
    e["status"] = SceneStateName(s.state);
    e["exit_code"] = s.exit_code >= 0 ? nlohmann::ordered_json(s.exit_code) : nlohmann::ordered_json();
    e["reason"] = s.reason;
    e["last_log_line"] = s.last_log_line;
    e["attempts"] = s.attempts;
    e["seconds"] = Number(s.seconds);
    e["started"] = s.started;
    e["finished"] = s.finished;
    e["job"] = s.job;
    e["host"] = s.host;
    e["scale"] = Number(s.scale);
    e["scale_sigma"] = Number(s.scale_sigma);
    e["scale_lo95"] = Number(s.scale_lo95);
    e["scale_hi95"] = Number(s.scale_hi95);
    e["scale_error_pct"] = Number(s.scale_error_pct);
    e["gravity_error_deg"] = Number(s.gravity_error_deg);
    e["f1_5cm"] = Number(s.f1_5cm);
    list.push_back(e);
  }
  nlohmann::ordered_json c;
  for (const char* name : {"queued", "running", "done", "refused", "failed"}) c[name] = counts[name];
  j["counts"] = c;
  j["scenes"] = list;
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

std::string BatchStatusTable(const std::vector<SceneStatus>& scenes) {
  std::size_t id_width = 5;
  for (const auto& s : scenes) id_width = std::max(id_width, std::min<std::size_t>(s.id.size(), 32));
  char line[512];
  std::snprintf(line, sizeof line, "%-*s  %-8s %4s  %8s %7s %8s %6s  %s\n", static_cast<int>(id_width), "scene", "status",
                "exit", "scale", "sigma%", "err%", "F1@5cm", "detail");
  std::string t = line;
  for (const auto& s : scenes) {
    const double sigma_pct = s.scale_sigma / s.scale * 100;
    std::string detail = s.reason;
    if (s.state == SceneState::kFailed && !s.last_log_line.empty() && s.last_log_line != s.reason)
      detail += (detail.empty() ? "" : " | last log line: ") + s.last_log_line;
    if (s.state == SceneState::kDone && !s.job.empty()) detail = s.job + ", " + Fixed(s.seconds, "%.0f s");
    if (s.state == SceneState::kRunning) detail = s.job + (s.host.empty() ? "" : " on " + s.host) + ": " + s.reason;
    std::snprintf(line, sizeof line, "%-*s  %-8s %4s  %8s %7s %8s %6s  %s\n", static_cast<int>(id_width),
                  Clip(s.id, 32).c_str(), SceneStateName(s.state).c_str(),
                  s.exit_code >= 0 ? std::to_string(s.exit_code).c_str() : "-", Fixed(s.scale, "%.4f").c_str(),
                  Fixed(sigma_pct, "%.2f").c_str(), Fixed(s.scale_error_pct, "%+.2f").c_str(), Fixed(s.f1_5cm, "%.3f").c_str(),
                  Clip(detail, 110).c_str());
    t += line;
  }
  return t;
}

}  // namespace metricsfm
