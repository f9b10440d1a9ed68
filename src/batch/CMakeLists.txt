# The batch manifest and the summary across scenes (docs/batch.md); the engines are in pipeline.
metricsfm_add_stage(batch
  SOURCES manifest.cpp summary.cpp
  DEPS metricsfm_common nlohmann_json::nlohmann_json)
