metricsfm_add_stage(dense
  SOURCES colmap_mat.cpp views.cpp patch_match.cpp geometric_filter.cpp
          scene_planes.cpp manhattan_walls.cpp planar_fill.cpp depth_maps.cpp dense.cpp
  DEPS metricsfm_common metricsfm_io metricsfm_sfm nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc
       Threads::Threads)
