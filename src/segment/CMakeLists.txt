# Plane segmentation: the plane analysis of metricsfm_geometry on an aligned cloud, turned into
# segments; also the WS/aligned/ writers and readers.
metricsfm_add_stage(segment
  SOURCES segment.cpp aligned_io.cpp
  DEPS metricsfm_geometry metricsfm_io metricsfm_common nlohmann_json::nlohmann_json)
