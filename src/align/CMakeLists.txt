# Gravity and floor alignment, on the plane analysis of metricsfm_geometry; the images' vertical
# edges through OpenCV's line segment detector (images spread over OpenMP threads).
find_package(OpenMP REQUIRED COMPONENTS CXX)
metricsfm_add_stage(align
  SOURCES camera_up.cpp vertical_lines.cpp plane_up.cpp standing.cpp floor.cpp align.cpp align_options.cpp
  DEPS metricsfm_geometry metricsfm_segment metricsfm_io metricsfm_common opencv_core opencv_imgcodecs opencv_imgproc
       OpenMP::OpenMP_CXX)
