add_library(metricsfm_dense_eval STATIC dense_eval.cpp)
target_compile_options(metricsfm_dense_eval PRIVATE ${METRICSFM_WARNINGS})
# The scorer ray-casts the synthetic room (visibility) with the generator's own tracer.
target_include_directories(metricsfm_dense_eval PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(metricsfm_dense_eval PUBLIC metricsfm_synth metricsfm_test_util nlohmann_json::nlohmann_json)

metricsfm_add_test(test_dense SOURCES test_dense.cpp
                   DEPS metricsfm_dense metricsfm_dense_eval metricsfm_synth opencv_core)
target_include_directories(test_dense PRIVATE ${PROJECT_SOURCE_DIR}/src)

# Benchmark (not a ctest test): bench/dense_synth.sh drives it.
add_executable(bench_dense bench_dense.cpp)
target_compile_options(bench_dense PRIVATE ${METRICSFM_WARNINGS})
target_link_libraries(bench_dense PRIVATE metricsfm_dense metricsfm_dense_eval)
