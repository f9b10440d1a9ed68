// Internal to src/pipeline's batch: the plan a batch folder keeps (OUT/batch.json) and the record
// a scene's task keeps in its workspace (WS/batch_task.json).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "metricsfm/pipeline/batch.hpp"

namespace metricsfm::batch_internal {

// One scene as the plan holds it: the manifest row and the commands its task runs (argv without
// the program and the --threads its engine adds).
struct PlannedScene {
  BatchScene scene;
  std::string digest;  // of the row's inputs and options and of metricsfm's version
  std::vector<std::vector<std::string>> commands;
};

struct Plan {
  std::filesystem::path manifest, program;
  std::vector<PlannedScene> scenes;
};

std::vector<std::vector<std::string>> SceneCommands(const BatchScene& scene, const std::filesystem::path& workspace,
                                                    const BatchOptions& options);
std::string SceneDigest(const BatchScene& scene);
void WritePlan(const BatchFolder& folder, const Plan& plan);
// Throws kBadInput when OUT/batch.json is absent or unreadable (OUT is not a batch folder).
Plan ReadPlan(const BatchFolder& folder);

// WS/batch_task.json.
struct TaskRecord {
  std::string state;  // "queued", "running", "finished"; "" when there is none
  std::string digest;
  int exit_code = -1;
  std::string reason, last_log_line, started, finished, job, host;
  int attempts = 0;
  double seconds = 0;
};
TaskRecord ReadTaskRecord(const std::filesystem::path& file);  // an empty record when absent or unreadable
void WriteTaskRecord(const std::filesystem::path& file, const TaskRecord& record);

std::string UtcNow();                  // 2026-12-17T04:05:06Z
std::string HostName();
std::filesystem::path ThisProgram();   // /proc/self/exe

}  // namespace metricsfm::batch_internal
