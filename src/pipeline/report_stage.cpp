// WS/report.html: rendered from the workspace's JSON artifacts, so it can be rebuilt at any time.
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/pipeline/scale_stage.hpp"
#include "metricsfm/report.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

std::string TextIfExists(const fs::path& file) { return fs::exists(file) ? ReadFileToString(file) : std::string(); }

}  // namespace

fs::path RunReport(const Workspace& ws) {
  RunReportInputs in;
  in.workspace = ws.root().string();
  in.report_json = TextIfExists(ws.report());
  in.transform_json = TextIfExists(ws.transform());
  in.segments_json = TextIfExists(ws.segments_json());
  in.eval_json = TextIfExists(ws.eval_json());
  in.room_json = TextIfExists(ws.room_json());
  in.floor_plan_svg = TextIfExists(ws.floor_plan_svg());
  const std::string page = RenderRunReport(in);
  WriteFileAtomically(ws.report_html(), [&](std::ofstream& f) { f << page; }, false);
  return ws.report_html();
}

}  // namespace metricsfm
