// The furniture priors table: strict parsing (every value checked, errors name the file and
// the class), region selection and enabling of optional classes.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/scale.hpp"

namespace metricsfm {
namespace {

using nlohmann::json;

[[noreturn]] void Bad(const std::string& source, const std::string& where, const std::string& problem) {
  ThrowBadInput(source, where, problem);
}

double Number(const json& j, const char* key, const std::string& source, const std::string& where) {
  if (!j.contains(key)) Bad(source, where, std::string("missing \"") + key + "\"");
  if (!j[key].is_number()) Bad(source, where, std::string("\"") + key + "\" is not a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) Bad(source, where, std::string("\"") + key + "\" is not finite");
  return v;
}

std::string Text(const json& j, const char* key, const std::string& source, const std::string& where,
                 bool required) {
  if (!j.contains(key)) {
    if (required) Bad(source, where, std::string("missing \"") + key + "\"");
    return "";
  }
  if (!j[key].is_string()) Bad(source, where, std::string("\"") + key + "\" is not a string");
  return j[key].get<std::string>();
}

PriorSurface ParseSurface(const std::string& s, const std::string& source, const std::string& where) {
  if (s.empty() || s == "horizontal") return PriorSurface::kHorizontal;
  if (s == "vertical_top") return PriorSurface::kVerticalTop;
  if (s == "point") return PriorSurface::kPoint;
  Bad(source, where, "unknown surface \"" + s + "\" (horizontal, vertical_top or point)");
}

void CheckHeight(double mean, double sd, const std::string& source, const std::string& where) {
  if (!(mean > 0.05 && mean < 10)) Bad(source, where, "mean height must lie in 0.05-10 m");
  if (!(sd > 0 && sd < mean)) Bad(source, where, "sd must be positive and below the mean");
}

// The "regions" list (may be empty) and the selected region: `region_in`, else the table's
// default_region; an unknown one is refused.
std::set<std::string> ParseRegions(const json& root, const std::string& source) {
  std::set<std::string> regions;
  if (root.contains("regions")) {
    if (!root["regions"].is_array()) Bad(source, "", "\"regions\" is not a list");
    for (const auto& r : root["regions"]) {
      if (!r.is_string()) Bad(source, "regions", "a region is not a string");
      regions.insert(r.get<std::string>());
    }
  }
  return regions;
}

std::string SelectRegion(const json& root, const std::set<std::string>& regions, const std::string& region_in,
                         const std::string& source) {
  std::string region = region_in.empty() ? Text(root, "default_region", source, "", false) : region_in;
  if (!region.empty() && !regions.empty() && !regions.count(region)) {
    std::string list;
    for (const auto& r : regions) list += (list.empty() ? "" : ", ") + r;
    Bad(source, "", "unknown region \"" + region + "\" (the table has " + list + ")");
  }
  return region;
}

// "range": [lo, hi], else mean +/- 2.5 sd.
void ParseRange(const json& c, FurniturePrior& p, const std::string& source, const std::string& where) {
  if (c.contains("range")) {
    const json& r = c["range"];
    if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number())
      Bad(source, where, "\"range\" must be [lo, hi]");
    p.lo = r[0].get<double>();
    p.hi = r[1].get<double>();
    if (!(p.lo < p.hi)) Bad(source, where, "\"range\" must have lo < hi");
  } else {
    p.lo = p.mean - 2.5 * p.sd;
    p.hi = p.mean + 2.5 * p.sd;
  }
}

void ParseMarks(const json& c, FurniturePrior& p, const std::string& source, const std::string& where) {
  if (!c.contains("marks")) return;
  if (!c["marks"].is_array()) Bad(source, where, "\"marks\" is not a list");
  for (const auto& m : c["marks"]) {
    if (!m.is_number() || !(m.get<double>() > 0.05 && m.get<double>() < 10))
      Bad(source, where, "a mark is not a height in 0.05-10 m");
    p.marks.push_back(m.get<double>());
  }
  if (!p.marks.empty()) {
    p.mark_sd = Number(c, "mark_sd", source, where);
    if (!(p.mark_sd > 0)) Bad(source, where, "\"mark_sd\" must be positive");
  }
}

// "min_size" and "max_size": [length, width] of the smallest and largest plausible surface.
void ParseSizes(const json& c, FurniturePrior& p, const std::string& source, const std::string& where) {
  if (c.contains("min_size")) {
    const json& m = c["min_size"];
    if (!m.is_array() || m.size() != 2 || !m[0].is_number() || !m[1].is_number() || m[0].get<double>() < 0 ||
        m[1].get<double>() < 0 || m[1].get<double>() > m[0].get<double>())
      Bad(source, where, "\"min_size\" must be [length, width] with 0 <= width <= length");
    p.min_length = m[0].get<double>();
    p.min_width = m[1].get<double>();
  }
  if (c.contains("max_size")) {
    const json& m = c["max_size"];
    if (!m.is_array() || m.size() != 2 || !m[0].is_number() || !m[1].is_number() || m[1].get<double>() <= 0 ||
        m[1].get<double>() > m[0].get<double>() || m[0].get<double>() < p.min_length)
      Bad(source, where, "\"max_size\" must be [length, width] with 0 < width <= length, not below min_size");
    p.max_length = m[0].get<double>();
    p.max_width = m[1].get<double>();
  }
}

// A class's "regions" entries (each checked); the selected region's mean/sd replace the class's.
void ApplyRegion(const json& c, FurniturePrior& p, const std::set<std::string>& regions, const std::string& region,
                 const std::string& source, const std::string& where) {
  if (!c.contains("regions")) return;
  if (!c["regions"].is_object()) Bad(source, where, "\"regions\" is not an object");
  for (const auto& [name, v] : c["regions"].items()) {
    if (!regions.empty() && !regions.count(name)) Bad(source, where, "region \"" + name + "\" is not in \"regions\"");
    if (!v.is_object()) Bad(source, where + " region " + name, "not an object");
    if (name != region) continue;
    if (v.contains("mean")) p.mean = Number(v, "mean", source, where + " region " + name);
    if (v.contains("sd")) p.sd = Number(v, "sd", source, where + " region " + name);
  }
}

struct Tail {
  double weight = 0, sd_factor = 3;
};

// "tail_weight" in [0, 0.5) and "tail_sd_factor" in (1, 10], at the table's top level (the default
// of every class) or on one class.
Tail ParseTail(const json& j, Tail tail, const std::string& source, const std::string& where) {
  if (j.contains("tail_weight")) {
    tail.weight = Number(j, "tail_weight", source, where);
    if (!(tail.weight >= 0 && tail.weight < 0.5)) Bad(source, where, "\"tail_weight\" must lie in 0-0.5");
  }
  if (j.contains("tail_sd_factor")) {
    tail.sd_factor = Number(j, "tail_sd_factor", source, where);
    if (!(tail.sd_factor > 1 && tail.sd_factor <= 10)) Bad(source, where, "\"tail_sd_factor\" must lie in 1-10");
  }
  return tail;
}

// classes[i]; `names` collects the names seen so far (a class listed twice is refused).
FurniturePrior ParseClass(const json& c, std::size_t i, const std::set<std::string>& regions, const std::string& region,
                          std::set<std::string>& names, const std::string& source, const Tail& table_tail) {
  std::string where = "classes[" + std::to_string(i) + "]";
  if (!c.is_object()) Bad(source, where, "not an object");
  FurniturePrior p;
  p.name = Text(c, "name", source, where, true);
  where += " \"" + p.name + "\"";
  if (p.name.empty() || p.name == "background") Bad(source, where, "a class needs a name other than \"background\"");
  if (!names.insert(p.name).second) Bad(source, where, "class listed twice");
  p.description = Text(c, "description", source, where, false);
  p.surface = ParseSurface(Text(c, "surface", source, where, false), source, where);
  p.mean = Number(c, "mean", source, where);
  p.sd = Number(c, "sd", source, where);
  ParseRange(c, p, source, where);
  ParseMarks(c, p, source, where);
  ParseSizes(c, p, source, where);
  const std::string below = Text(c, "below", source, where, false);
  if (!below.empty() && below != "open" && below != "any") Bad(source, where, "\"below\" must be \"open\" or \"any\"");
  p.open_below = below == "open";
  p.weight = c.contains("weight") ? Number(c, "weight", source, where) : 1.0;
  if (!(p.weight > 0)) Bad(source, where, "\"weight\" must be positive");
  if (c.contains("default") && !c["default"].is_boolean()) Bad(source, where, "\"default\" is not true/false");
  p.enabled = c.value("default", true);
  const Tail tail = ParseTail(c, table_tail, source, where);
  p.tail_weight = tail.weight;
  p.tail_sd_factor = tail.sd_factor;
  p.source = Text(c, "source", source, where, false);
  ApplyRegion(c, p, regions, region, source, where);
  CheckHeight(p.mean, p.sd, source, where);
  return p;
}

// Enables the classes named in `enable`; refuses an unknown name, and a table with none enabled.
void EnableClasses(PriorTable& table, const std::vector<std::string>& enable, const std::string& source) {
  for (const auto& name : enable) {
    auto it = std::find_if(table.classes.begin(), table.classes.end(),
                           [&](const FurniturePrior& p) { return p.name == name; });
    if (it == table.classes.end()) Bad(source, "", "no class \"" + name + "\" to enable");
    it->enabled = true;
  }
  if (std::none_of(table.classes.begin(), table.classes.end(), [](const FurniturePrior& p) { return p.enabled; }))
    Bad(source, "", "no class is enabled (\"default\": true)");
}

json ParseRoot(const std::string& json_text, const std::string& source) {
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::parse_error& e) {
    Bad(source, "byte " + std::to_string(e.byte), "not valid JSON");
  }
  if (!root.is_object()) Bad(source, "", "not a JSON object");
  if (root.value("format", std::string()) != "metricsfm-furniture-priors")
    Bad(source, "", "\"format\" is not \"metricsfm-furniture-priors\"");
  if (root.contains("units") && root["units"] != "metres") Bad(source, "", "\"units\" must be \"metres\"");
  return root;
}

}  // namespace

const FurniturePrior* PriorTable::Find(const std::string& name) const {
  for (const auto& c : classes)
    if (c.name == name) return &c;
  return nullptr;
}

PriorTable ParsePriors(const std::string& json_text, const std::string& source, const std::string& region_in,
                       const std::vector<std::string>& enable) {
  const json root = ParseRoot(json_text, source);
  const std::set<std::string> regions = ParseRegions(root, source);
  PriorTable table;
  table.region = SelectRegion(root, regions, region_in, source);
  if (root.contains("background_weight")) {
    table.background_weight = Number(root, "background_weight", source, "");
    if (!(table.background_weight > 0 && table.background_weight < 1))
      Bad(source, "", "\"background_weight\" must lie strictly between 0 and 1");
  }
  if (!root.contains("classes") || !root["classes"].is_array() || root["classes"].empty())
    Bad(source, "", "\"classes\" must be a non-empty list");
  std::set<std::string> names;
  const Tail table_tail = ParseTail(root, Tail{}, source, "");
  for (std::size_t i = 0; i < root["classes"].size(); ++i)
    table.classes.push_back(ParseClass(root["classes"][i], i, regions, table.region, names, source, table_tail));
  EnableClasses(table, enable, source);
  return table;
}

PriorTable LoadPriors(const std::filesystem::path& file, const std::string& region,
                      const std::vector<std::string>& enable) {
  PriorTable t = ParsePriors(ReadFileToString(file), file.string(), region, enable);
  t.file = file;
  return t;
}

PriorTable BundledPriors(const std::string& region, const std::vector<std::string>& enable) {
  return ParsePriors(BundledPriorsJson(), "datasets/furniture_priors.json (bundled)", region, enable);
}

}  // namespace metricsfm
