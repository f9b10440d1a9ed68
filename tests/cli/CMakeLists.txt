metricsfm_add_test(test_cli SOURCES test_cli.cpp DEPS nlohmann_json::nlohmann_json)
add_dependencies(test_cli metricsfm)

# README's usage lines. Most of them read one reconstructed demo room: a ctest fixture builds it
# once (cli_demo_build) into a folder that every test process is told of, and removes it after.
set(demo_dir ${CMAKE_CURRENT_BINARY_DIR}/shared_demo)
metricsfm_add_test(test_cli_usage SOURCES test_cli_usage.cpp DEPS nlohmann_json::nlohmann_json
                   PROPERTIES FIXTURES_REQUIRED cli_demo ENVIRONMENT METRICSFM_CLI_SHARED=${demo_dir})
add_dependencies(test_cli_usage metricsfm)
add_test(NAME cli_demo_reset COMMAND ${CMAKE_COMMAND} -E rm -rf ${demo_dir})
set_tests_properties(cli_demo_reset PROPERTIES FIXTURES_SETUP cli_demo_fresh)
add_test(NAME cli_demo_build COMMAND test_cli_usage --gtest_filter=CliUsage.ReconstructWritesTheSparseAndDenseModelOnly)
set_tests_properties(cli_demo_build PROPERTIES FIXTURES_REQUIRED cli_demo_fresh FIXTURES_SETUP cli_demo TIMEOUT 1800
                     ENVIRONMENT METRICSFM_CLI_SHARED=${demo_dir})
add_test(NAME cli_demo_cleanup COMMAND ${CMAKE_COMMAND} -E rm -rf ${demo_dir})
set_tests_properties(cli_demo_cleanup PROPERTIES FIXTURES_CLEANUP "cli_demo;cli_demo_fresh")

metricsfm_add_test(test_hardening SOURCES test_hardening.cpp)
add_dependencies(test_hardening metricsfm)
