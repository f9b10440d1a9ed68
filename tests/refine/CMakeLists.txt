metricsfm_add_test(test_refine SOURCES test_refine.cpp test_metric.cpp DEPS metricsfm_refine metricsfm_synth ${PCL_IO_LIBRARIES})
