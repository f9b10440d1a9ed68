# Plane segmentation: voxels from the cloud's own spacing, PCL normals (OpenMP) and region growing.
find_package(OpenMP REQUIRED COMPONENTS CXX)
metricsfm_add_stage(segment
  SOURCES planes.cpp segment.cpp segment_options.cpp
  DEPS metricsfm_io metricsfm_common OpenMP::OpenMP_CXX)
target_include_directories(metricsfm_segment SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(metricsfm_segment PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
  ${PCL_FEATURES_LIBRARIES} ${PCL_SEGMENTATION_LIBRARIES})
