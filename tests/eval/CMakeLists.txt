metricsfm_add_test(test_eval SOURCES test_eval.cpp DEPS metricsfm_eval metricsfm_synth nlohmann_json::nlohmann_json)
# Benchmark (not a ctest test): nearest-neighbour distances, 1 M against 1 M points.
add_executable(bench_eval_distances bench_distances.cpp)
target_compile_options(bench_eval_distances PRIVATE ${METRICSFM_WARNINGS})
target_link_libraries(bench_eval_distances PRIVATE metricsfm_eval)
