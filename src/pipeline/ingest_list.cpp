// WS/ingest.json: the image folder and what ingest found in it (docs/formats.md).
#include "metricsfm/error.hpp"
#include "metricsfm/internal/json.hpp"
#include "metricsfm/pipeline/artifacts.hpp"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace metricsfm {

void WriteIngestList(const fs::path& file, const IngestResult& in, const fs::path& folder) {
  ordered_json j;
  j["folder"] = fs::absolute(folder).string();
  j["image_folder"] = "image_links";
  j["images"] = ordered_json::array();
  for (const auto& im : in.images)
    j["images"].push_back({{"name", im.name}, {"file", im.file}, {"width", im.width}, {"height", im.height}, {"camera", im.camera},
                           {"make", im.make}, {"model", im.model}, {"orientation", im.orientation},
                           {"focal_px", im.focal_px}, {"focal_from_exif", im.focal_from_exif},
                           {"capture_time", im.capture_time}});
  j["cameras"] = ordered_json::array();
  for (const auto& c : in.cameras)
    j["cameras"].push_back({{"id", c.id}, {"make", c.make}, {"model", c.model}, {"width", c.camera.width},
                            {"height", c.camera.height}, {"focal_px", c.camera.params[0]}, {"prior", c.prior_focal_length}});
  j["warnings"] = in.warnings;
  json_util::WriteJsonFile(file, j, 2);
}

IngestList ReadIngestList(const fs::path& file) {
  const ordered_json j = json_util::ReadJsonFile(file);
  if (!j.is_object() || !j.contains("folder") || !j["folder"].is_string())
    ThrowBadInput(file.string(), "", "no \"folder\" entry: run the sparse stage again");
  IngestList list;
  list.folder = j["folder"].get<std::string>();
  list.staged = j.value("image_folder", "") == "image_links";
  if (j.contains("images") && j["images"].is_array())
    for (const auto& im : j["images"]) {
      const std::string name = im.is_object() ? im.value("name", "") : "";
      list.image_names.push_back(name);
      list.image_files.push_back(im.is_object() ? im.value("file", name) : "");
    }
  return list;
}

}  // namespace metricsfm
