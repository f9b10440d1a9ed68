metricsfm_add_test(test_cli SOURCES test_cli.cpp DEPS metricsfm_synth nlohmann_json::nlohmann_json)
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

# HEIC/HEVC twins and odd file names: they reuse the fixture's demo scene and its JPEG run.
metricsfm_add_test(test_input_files SOURCES test_input_files.cpp DEPS metricsfm_ingest nlohmann_json::nlohmann_json
                   PROPERTIES FIXTURES_REQUIRED cli_demo ENVIRONMENT METRICSFM_CLI_SHARED=${demo_dir} TIMEOUT 1800)
add_dependencies(test_input_files metricsfm)

# SIGKILL during the dense stereo, then resume: compared with the fixture's uninterrupted run.
metricsfm_add_test(test_resume SOURCES test_resume.cpp
                   PROPERTIES FIXTURES_REQUIRED cli_demo ENVIRONMENT METRICSFM_CLI_SHARED=${demo_dir} TIMEOUT 1800)
add_dependencies(test_resume metricsfm)

# The CLI fuzzer (bench/fuzz_cli.cpp), 500 vectors: any signal, stray exit code or multi-line
# error fails the test (bench/fuzz.sh cli runs 10,000).
add_test(NAME CliFuzz.FiveHundredArgumentVectors
         COMMAND fuzz_cli --runs 500 --seed 7 --out ${CMAKE_CURRENT_BINARY_DIR}/fuzz_cli)
set_tests_properties(CliFuzz.FiveHundredArgumentVectors PROPERTIES TIMEOUT 600)

# metricsfm batch: manifests, the Slurm script, states; three small rooms on the local pool and on
# a one-node Slurm started by the test (munge + slurm-wlm), then a rerun after the fix.
metricsfm_add_test(test_batch SOURCES test_batch.cpp DEPS metricsfm_pipeline nlohmann_json::nlohmann_json
                   PROPERTIES TIMEOUT 1800)
add_dependencies(test_batch metricsfm)

# The demo room's run page in headless Chromium: the 3D view and a two-click measurement.
metricsfm_add_test(test_report_view SOURCES test_report_view.cpp DEPS nlohmann_json::nlohmann_json
                   PROPERTIES FIXTURES_REQUIRED cli_demo ENVIRONMENT METRICSFM_CLI_SHARED=${demo_dir})
add_dependencies(test_report_view metricsfm)
