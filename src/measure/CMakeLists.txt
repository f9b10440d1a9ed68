# Room measurements from the labelled metric cloud (docs/measure.md).
metricsfm_add_stage(measure
  SOURCES room.cpp walls.cpp outline.cpp oblique.cpp doors.cpp options.cpp
  DEPS metricsfm_segment metricsfm_geometry metricsfm_io metricsfm_common Eigen3::Eigen)
