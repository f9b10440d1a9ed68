#include <fstream>

#include "metricsfm/error.hpp"
#include "metricsfm/internal/json.hpp"
#include "metricsfm/io/atomic_file.hpp"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace metricsfm::json_util {

ordered_json ReadJsonFile(const fs::path& file) {
  std::ifstream in(file);
  if (!in) ThrowBadInput(file.string(), "", "cannot be opened");
  try {
    return ordered_json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    ThrowBadInput(file.string(), "", std::string("not valid JSON: ") + e.what());
  }
}

namespace {

// A file name need not be UTF-8 (a Latin-1 camera card): its bad bytes become U+FFFD rather than
// an exception halfway through a stage.
template <typename Json>
std::string Dump(const Json& j, int indent) {
  return j.dump(indent, ' ', false, nlohmann::detail::error_handler_t::replace);
}

}  // namespace

ordered_json ReadJsonFileOrEmpty(const fs::path& file) {
  if (!fs::exists(file)) return ordered_json::object();
  return ReadJsonFile(file);
}

void WriteJsonFile(const fs::path& file, const ordered_json& j, int indent) {
  WriteFileAtomically(file, [&](std::ofstream& out) { out << Dump(j, indent) << "\n"; }, false);
}

void WriteJsonFile(const fs::path& file, const nlohmann::json& j, int indent) {
  WriteFileAtomically(file, [&](std::ofstream& out) { out << Dump(j, indent) << "\n"; }, false);
}

ordered_json MatrixToJson(const Eigen::MatrixXd& m) {
  ordered_json rows = ordered_json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    ordered_json row = ordered_json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

Eigen::MatrixXd MatrixFromJson(const ordered_json& j, int rows, int cols, const std::string& file,
                               const std::string& key) {
  const std::string bad = "\"" + key + "\" must be " + std::to_string(rows) + " rows of " + std::to_string(cols) + " numbers";
  if (!j.is_array() || static_cast<int>(j.size()) != rows) ThrowBadInput(file, "", bad);
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    if (!j[r].is_array() || static_cast<int>(j[r].size()) != cols) ThrowBadInput(file, "", bad);
    for (int c = 0; c < cols; ++c) {
      if (!j[r][c].is_number()) ThrowBadInput(file, "", bad);
      m(r, c) = j[r][c].get<double>();
    }
  }
  return m;
}

}  // namespace metricsfm::json_util
