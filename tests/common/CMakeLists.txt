metricsfm_add_test(test_common SOURCES test_progress.cpp)
