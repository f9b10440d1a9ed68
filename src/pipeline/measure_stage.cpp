#include "metricsfm/pipeline/measure_stage.hpp"

#include "metricsfm/error.hpp"
#include "metricsfm/floorplan.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/pipeline/artifacts.hpp"
#include "metricsfm/pipeline/scale_stage.hpp"
#include "metricsfm/stopwatch.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// The labelled metric cloud and the segments' classes.
RoomInputs LoadRoomInputs(const Workspace& ws, const TransformRecord& t) {
  const fs::path cloud_file = ws.metric() / "segments.ply";
  if (!fs::is_regular_file(cloud_file))
    ThrowBadInput(cloud_file.string(), "", "missing: run 'metricsfm scale' first");
  RoomInputs in;
  PointCloud cloud = ReadPly(cloud_file);
  const ScalarField* labels = cloud.FindField("segment");
  if (!labels || labels->values.size() != cloud.size())
    ThrowBadInput(cloud_file.string(), "", "needs a \"segment\" field with one value per point");
  in.points = std::move(cloud.positions);
  in.labels.reserve(labels->values.size());
  for (double v : labels->values) in.labels.push_back(static_cast<int>(v));
  in.segments = ReadSegmentsJson(ws.segments_json());
  in.scale_rel_sigma = t.scale_sigma / t.scale;
  return in;
}

// WS/metric/floor_plan.svg and .dxf; a room without an outline has none (and old ones go).
void WriteFloorPlans(const Workspace& ws, const RoomMeasurements& room) {
  std::error_code ec;
  if (room.outline.size() < 3) {
    fs::remove(ws.floor_plan_svg(), ec);
    fs::remove(ws.floor_plan_dxf(), ec);
    return;
  }
  const FloorPlan plan = BuildFloorPlan(room);
  const std::string svg = FloorPlanSvg(plan, "floor plan of " + ws.root().filename().string());
  WriteFileAtomically(ws.floor_plan_svg(), [&](std::ofstream& f) { f << svg; }, false);
  WriteFloorPlanDxf(plan, ws.floor_plan_dxf());
}

}  // namespace

MeasureSummary RunMeasure(const MeasureStageOptions& o, Workspace& ws) {
  o.Check();
  const Stopwatch clock;
  if (!fs::is_regular_file(ws.transform()))
    ThrowBadInput(ws.transform().string(), "", "missing: run 'metricsfm scale' first");
  const TransformRecord t = ReadTransformJson(ws.transform());
  if (!t.metric() || !(t.scale > 0))
    throw Error(ErrorKind::kScaleUndetermined, "no metric model to measure: the scale is undetermined (" + t.reason + ")");
  const OptionList options = o.measure.ToList();
  const std::string fp = Fingerprint(FileFingerprint(ws.metric() / "segments.ply") + "|" + FileFingerprint(ws.transform()) +
                                     "|" + FileFingerprint(ws.segments_json()) + "|" + options.Text());
  MeasureSummary s;
  s.room_json = ws.room_json();
  const bool current = !o.force && ws.StageDone("measure", fp) && fs::is_regular_file(ws.room_json());
  s.room = MeasureRoom(LoadRoomInputs(ws, t), o.measure);  // cheap: the summary is printed either way
  s.seconds = clock.Seconds();
  if (current) {
    s.resumed = true;
    ws.RecordResumed("measure");
    if (!fs::is_regular_file(ws.floor_plan_svg()) || !fs::is_regular_file(ws.floor_plan_dxf())) {
      WriteFloorPlans(ws, s.room);  // a workspace measured before the floor plans existed
      RunReport(ws);
    }
    return s;
  }
  ws.ClearStage("measure");
  WriteRoomJson(ws.room_json(), s.room, t.scale, t.scale_sigma);
  WriteFloorPlans(ws, s.room);
  std::vector<std::pair<std::string, double>> figures{{"seconds", s.seconds}};
  auto add = [&](const char* key, const Measurement& m) {
    if (m.known()) figures.emplace_back(key, m.value);
  };
  add("width_m", s.room.width);
  add("length_m", s.room.length);
  add("ceiling_height_m", s.room.ceiling_height);
  add("floor_area_m2", s.room.floor_area);
  ws.RecordStage("measure", figures, options, s.room.warnings);
  ws.MarkStageDone("measure", fp);
  RunReport(ws);  // the page gains the room
  return s;
}

}  // namespace metricsfm
