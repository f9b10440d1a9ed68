# Geometry shared by the stages: similarity transforms of models and clouds.
metricsfm_add_stage(geometry
  SOURCES transform.cpp
  DEPS metricsfm_io metricsfm_common Eigen3::Eigen)
