// WS/sparse_models.json: the images of each sparse model and those of none.
#include "metricsfm/error.hpp"
#include "metricsfm/internal/json.hpp"
#include "metricsfm/pipeline/artifacts.hpp"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace metricsfm {

void WriteSparseModelsList(const fs::path& file, const SparseModelsList& list) {
  ordered_json j;
  j["models"] = ordered_json::array();
  for (std::size_t i = 0; i < list.models.size(); ++i)
    j["models"].push_back({{"model", "sparse/" + std::to_string(i)}, {"registered", list.models[i].size()},
                           {"images", list.models[i]}});
  j["unregistered"] = list.unregistered;
  json_util::WriteJsonFile(file, j, 2);
}

SparseModelsList ReadSparseModelsList(const fs::path& file) {
  const ordered_json j = json_util::ReadJsonFile(file);
  const auto names = [&](const ordered_json& a, const std::string& what) {
    if (!a.is_array()) ThrowBadInput(file.string(), what, "expected an array of image names");
    std::vector<std::string> out;
    for (const auto& n : a) {
      if (!n.is_string()) ThrowBadInput(file.string(), what, "expected an array of image names");
      out.push_back(n.get<std::string>());
    }
    return out;
  };
  if (!j.is_object() || !j.contains("models") || !j["models"].is_array() || !j.contains("unregistered"))
    ThrowBadInput(file.string(), "", "expected \"models\" and \"unregistered\": run the sparse stage again");
  SparseModelsList list;
  for (const auto& m : j["models"]) {
    if (!m.is_object() || !m.contains("images")) ThrowBadInput(file.string(), "models", "an entry without \"images\"");
    list.models.push_back(names(m["images"], "models"));
  }
  list.unregistered = names(j["unregistered"], "unregistered");
  return list;
}

}  // namespace metricsfm
