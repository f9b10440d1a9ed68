// WS/metric/room.json (docs/measure.md).
#include <cmath>

#include "metricsfm/internal/json.hpp"
#include "metricsfm/pipeline/artifacts.hpp"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace metricsfm {
namespace {

ordered_json Number(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

ordered_json FigureJson(const Measurement& m) {
  return {{"value", Number(m.value)}, {"lo95", Number(m.lo95)}, {"hi95", Number(m.hi95)}, {"basis", m.basis}};
}

}  // namespace

void WriteRoomJson(const fs::path& file, const RoomMeasurements& room, double scale, double scale_sigma) {
  ordered_json j;
  j["units"] = "metres";
  j["frame"] = "the metric model's: z up, floor at z = 0";
  j["width"] = FigureJson(room.width);
  j["length"] = FigureJson(room.length);
  j["ceiling_height"] = FigureJson(room.ceiling_height);
  j["floor_area"] = FigureJson(room.floor_area);
  j["outline"] = ordered_json::array();
  for (const auto& p : room.outline) j["outline"].push_back({p.x(), p.y()});
  j["outline_complete"] = room.outline_complete;
  j["axis_deg"] = room.axis_deg;
  j["walls"] = ordered_json::array();
  for (const auto& w : room.walls) {
    j["walls"].push_back({{"segment", w.segment}, {"normal", {w.normal.x(), w.normal.y()}}, {"offset", w.offset},
                          {"length", w.length}, {"seen_length", w.seen_length}, {"seen_fraction", w.seen_fraction},
                          {"rms", w.rms}, {"basis", w.seen ? "seen" : "extrapolated"}});
    if (w.from != w.to) j["walls"].back()["side"] = {{w.from.x(), w.from.y()}, {w.to.x(), w.to.y()}};
  }
  j["doors"] = ordered_json::array();
  for (const auto& d : room.doors)
    j["doors"].push_back({{"wall_segment", d.wall_segment}, {"centre", {d.centre.x(), d.centre.y()}}, {"kind", d.kind},
                          {"width", FigureJson(d.width)}, {"height", FigureJson(d.height)}});
  j["scale"] = {{"value", scale}, {"sigma", scale_sigma}};
  j["warnings"] = room.warnings;
  json_util::WriteJsonFile(file, j, 2);
}

}  // namespace metricsfm
