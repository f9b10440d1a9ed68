# Plane segmentation: the plane analysis of metricsfm_geometry on an aligned cloud, turned into
# segments.
metricsfm_add_stage(segment
  SOURCES segment.cpp segment_options.cpp side_cover.cpp
  DEPS metricsfm_geometry metricsfm_io metricsfm_common)
