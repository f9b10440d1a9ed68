metricsfm_add_test(test_cli SOURCES test_cli.cpp DEPS nlohmann_json::nlohmann_json)
add_dependencies(test_cli metricsfm)
