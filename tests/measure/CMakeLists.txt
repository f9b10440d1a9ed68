metricsfm_add_test(test_room SOURCES test_room.cpp DEPS metricsfm_measure)
