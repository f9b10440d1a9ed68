# Our CPU multi-view stereo (PatchMatch, geometric filter, scene planes) and COLMAP's Mat files.
metricsfm_add_stage(dense
  SOURCES colmap_mat.cpp views.cpp patch_match.cpp geometric_filter.cpp
          scene_planes.cpp manhattan_walls.cpp inner_walls.cpp planar_fill.cpp depth_maps.cpp mvs_options.cpp
          view_selection.cpp window_ncc.cpp
  DEPS metricsfm_io metricsfm_common opencv_core opencv_imgcodecs opencv_imgproc
       Threads::Threads)
