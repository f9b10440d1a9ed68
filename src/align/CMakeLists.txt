# Gravity and floor alignment (issue #5), on the plane analysis of the segment stage.
metricsfm_add_stage(align
  SOURCES camera_up.cpp align.cpp
  DEPS metricsfm_segment metricsfm_io)
