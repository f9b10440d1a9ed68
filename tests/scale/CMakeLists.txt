metricsfm_add_test(test_scale
  SOURCES test_priors.cpp test_estimator.cpp test_thesis.cpp thesis_reference.cpp test_scene_heights.cpp
  DEPS metricsfm_scale metricsfm_synth)
