// WS/report.html: rendered from the workspace's artifacts, so it can be rebuilt at any time.
#include <cstdlib>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/pipeline/artifacts.hpp"
#include "metricsfm/pipeline/scale_stage.hpp"
#include "metricsfm/report.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

std::string TextIfExists(const fs::path& file) { return fs::exists(file) ? ReadFileToString(file) : std::string(); }

// three.js and its orbit controls as Debian's libjs-three installs them (METRICSFM_THREE_JS_DIR
// names another copy of the same layout); "" when either is missing.
std::string ThreeJs() {
  const char* env = std::getenv("METRICSFM_THREE_JS_DIR");
  const fs::path dir = env && *env ? fs::path(env) : fs::path("/usr/share/javascript/three");
  const fs::path lib = dir / "three.min.js", controls = dir / "examples" / "js" / "controls" / "OrbitControls.js";
  if (!fs::is_regular_file(lib) || !fs::is_regular_file(controls)) return "";
  return ReadFileToString(lib) + "\n" + ReadFileToString(controls);
}

ViewClass ClassOf(const PlaneSegment& s) {
  if (s.is_floor) return ViewClass::kFloor;
  if (s.is_ceiling) return ViewClass::kCeiling;
  if (s.kind == SegmentClass::kVertical) return ViewClass::kVertical;
  if (s.kind == SegmentClass::kHorizontal) return ViewClass::kHorizontal;
  return ViewClass::kOther;
}

// The metric cloud with each point's class, subsampled for the page; empty (with the reason)
// when the model has no metric scale or its cloud is missing or unreadable.
ViewCloud LoadViewCloud(const Workspace& ws, const ReportOptions& o, std::string& reason) {
  const fs::path file = ws.metric() / "segments.ply";
  if (!fs::is_regular_file(ws.transform()) || !fs::is_regular_file(file) || !fs::is_regular_file(ws.segments_json())) {
    reason = "the metric cloud (WS/metric/segments.ply) is absent: the scale stage has not written a metric model";
    return {};
  }
  try {
    const TransformRecord t = ReadTransformJson(ws.transform());
    if (!t.metric() || !(t.scale > 0)) {
      reason = "the scale is undetermined, so there is no metric cloud to measure in";
      return {};
    }
    PointCloud cloud = ReadPly(file);
    const ScalarField* labels = cloud.FindField("segment");
    std::vector<ViewClass> by_id;
    for (const PlaneSegment& s : ReadSegmentsJson(ws.segments_json())) {
      if (s.id >= static_cast<int>(by_id.size())) by_id.resize(static_cast<std::size_t>(s.id) + 1, ViewClass::kOther);
      if (s.id >= 0) by_id[static_cast<std::size_t>(s.id)] = ClassOf(s);
    }
    ViewCloud view;
    view.positions = std::move(cloud.positions);
    view.colors = std::move(cloud.colors);
    view.classes.assign(view.positions.size(), ViewClass::kUnsegmented);
    for (std::size_t i = 0; labels && i < labels->values.size() && i < view.classes.size(); ++i) {
      const long id = static_cast<long>(labels->values[i]);
      if (id >= 0 && id < static_cast<long>(by_id.size())) view.classes[i] = by_id[static_cast<std::size_t>(id)];
    }
    view.scale_rel_sigma = t.scale_sigma / t.scale;
    return SubsampleViewCloud(view, o.max_view_points);
  } catch (const std::exception& e) {
    reason = std::string("the metric cloud could not be read (") + e.what() + ")";
    return {};
  }
}

}  // namespace

void ReportOptions::Check() const {
  if (max_view_points < 1000) throw Error(ErrorKind::kUsage, "report: max_view_points must be at least 1000");
}

fs::path RunReport(const Workspace& ws, const ReportOptions& o) {
  o.Check();
  RunReportInputs in;
  in.workspace = ws.root().string();
  in.report_json = TextIfExists(ws.report());
  in.transform_json = TextIfExists(ws.transform());
  in.segments_json = TextIfExists(ws.segments_json());
  in.eval_json = TextIfExists(ws.eval_json());
  in.room_json = TextIfExists(ws.room_json());
  in.floor_plan_svg = TextIfExists(ws.floor_plan_svg());
  in.cloud = LoadViewCloud(ws, o, in.no_view_reason);
  if (!in.cloud.positions.empty()) {
    in.three_js = ThreeJs();
    if (in.three_js.empty()) in.no_view_reason = "three.js was not found (install Debian's libjs-three: tools/setup.sh)";
  }
  const std::string page = RenderRunReport(in);
  WriteFileAtomically(ws.report_html(), [&](std::ofstream& f) { f << page; }, false);
  return ws.report_html();
}

}  // namespace metricsfm
