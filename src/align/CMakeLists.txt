# Gravity and floor alignment (issue #5), on the plane analysis of the segment stage; the
# images' vertical edges through OpenCV's line segment detector.
find_package(OpenMP REQUIRED COMPONENTS CXX)
metricsfm_add_stage(align
  SOURCES camera_up.cpp vertical_lines.cpp align.cpp align_options.cpp
  DEPS metricsfm_segment metricsfm_io metricsfm_common opencv_core opencv_imgcodecs opencv_imgproc OpenMP::OpenMP_CXX)
