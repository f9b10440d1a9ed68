metricsfm_add_test(test_eval SOURCES test_eval.cpp DEPS metricsfm_eval metricsfm_synth nlohmann_json::nlohmann_json)
