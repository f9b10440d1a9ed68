metricsfm_add_test(test_synth SOURCES test_synth.cpp DEPS metricsfm_synth)
