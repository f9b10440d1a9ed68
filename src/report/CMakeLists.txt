# Self-contained HTML reports.
metricsfm_add_stage(report SOURCES html.cpp eval_report.cpp run_report.cpp batch_report.cpp
  DEPS metricsfm_batch metricsfm_io metricsfm_common nlohmann_json::nlohmann_json)
