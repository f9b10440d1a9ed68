metricsfm_add_test(test_synth SOURCES test_synth.cpp test_synth_flat.cpp DEPS metricsfm_synth)
