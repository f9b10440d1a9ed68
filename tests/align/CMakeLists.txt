metricsfm_add_test(test_align SOURCES test_align.cpp test_align_tum.cpp align_fixture.cpp DEPS metricsfm_align metricsfm_synth)
