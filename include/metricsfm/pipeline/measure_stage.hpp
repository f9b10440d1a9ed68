// The measure stage's controller: WS/metric (segments.ply, transform.json) and WS/aligned's
// segment classes to WS/metric/room.json (docs/measure.md). Resumes when room.json is current.
#pragma once

#include <filesystem>

#include "metricsfm/measure.hpp"
#include "metricsfm/pipeline/workspace.hpp"

namespace metricsfm {

struct MeasureStageOptions {
  MeasureOptions measure;
  bool force = false;

  void Check() const { measure.Check(); }
};

struct MeasureSummary {
  RoomMeasurements room;
  bool resumed = false;
  double seconds = 0;
  std::filesystem::path room_json;
};

// Throws kScaleUndetermined when the workspace has no metric model (transform.json undetermined),
// kBadInput when WS/metric or WS/aligned is missing.
MeasureSummary RunMeasure(const MeasureStageOptions& options, Workspace& ws);

}  // namespace metricsfm
