# The scale stage's computation: estimate (metricsfm_scale), Ceres refinement of the similarity.
metricsfm_add_stage(refine
  SOURCES refine.cpp metric.cpp
  DEPS metricsfm_scale metricsfm_segment metricsfm_align metricsfm_geometry metricsfm_io metricsfm_common Ceres::ceres)
