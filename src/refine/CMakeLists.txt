metricsfm_add_stage(refine
  SOURCES refine.cpp apply.cpp
  DEPS metricsfm_scale metricsfm_segment metricsfm_align metricsfm_io Ceres::ceres nlohmann_json::nlohmann_json)
