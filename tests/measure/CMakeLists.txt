metricsfm_add_test(test_room SOURCES test_room.cpp test_doors.cpp DEPS metricsfm_measure)
