metricsfm_add_test(test_dense SOURCES test_dense.cpp
                   DEPS metricsfm_dense metricsfm_synth opencv_core)
