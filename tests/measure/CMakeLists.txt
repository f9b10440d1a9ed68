metricsfm_add_test(test_room SOURCES test_room.cpp test_oblique.cpp test_doors.cpp test_room_scan.cpp DEPS metricsfm_measure metricsfm_synth metricsfm_align)
