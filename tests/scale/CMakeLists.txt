metricsfm_add_test(test_scale
  SOURCES test_priors.cpp test_estimator.cpp test_thesis.cpp thesis_reference.cpp test_scene_heights.cpp scene_segments.cpp
  DEPS metricsfm_scale metricsfm_synth)
target_include_directories(test_scale PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
