metricsfm_add_test(test_scale
  SOURCES test_priors.cpp test_thesis.cpp
  DEPS metricsfm_scale metricsfm_synth)
target_include_directories(test_scale PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
