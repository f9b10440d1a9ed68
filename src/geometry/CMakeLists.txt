# Geometry shared by the stages: similarity transforms of models and clouds, the plane analysis
# of align and segment (PCL normals with OpenMP, region growing), an exact k-d tree, and
# cloud-to-cloud registration (FPFH + RANSAC, point-to-plane ICP). PCL is confined to this
# library (and io's PCD reader).
find_package(OpenMP REQUIRED COMPONENTS CXX)
metricsfm_add_stage(geometry
  SOURCES transform.cpp plane_analysis.cpp kdtree.cpp registration.cpp
  DEPS metricsfm_common metricsfm_io Eigen3::Eigen OpenMP::OpenMP_CXX)
target_include_directories(metricsfm_geometry SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(metricsfm_geometry PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
  ${PCL_FEATURES_LIBRARIES} ${PCL_SEGMENTATION_LIBRARIES} ${PCL_REGISTRATION_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES})
