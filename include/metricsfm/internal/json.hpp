// JSON helpers shared by our libraries (metricsfm_io; internal: it carries nlohmann types).
// Every JSON file metricsfm writes goes through WriteJsonFile, so it is written atomically.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace metricsfm::json_util {

// Parses `file`; kBadInput naming the file when it cannot be read or is not JSON.
nlohmann::ordered_json ReadJsonFile(const std::filesystem::path& file);
// As ReadJsonFile, but an absent file is an empty object.
nlohmann::ordered_json ReadJsonFileOrEmpty(const std::filesystem::path& file);
// Writes j.dump(indent) and a newline to a temporary name, then renames it over `file`. (A plain
// json writes its keys sorted, an ordered_json in insertion order.)
void WriteJsonFile(const std::filesystem::path& file, const nlohmann::ordered_json& j, int indent);
void WriteJsonFile(const std::filesystem::path& file, const nlohmann::json& j, int indent);

// Matrices as arrays of rows.
nlohmann::ordered_json MatrixToJson(const Eigen::MatrixXd& m);
// A rows x cols array of numbers; kBadInput naming `file` and `key` when it is not.
Eigen::MatrixXd MatrixFromJson(const nlohmann::ordered_json& j, int rows, int cols, const std::string& file,
                               const std::string& key);

}  // namespace metricsfm::json_util
