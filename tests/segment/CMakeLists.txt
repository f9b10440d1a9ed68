metricsfm_add_test(test_segment SOURCES test_segment.cpp ../align/align_fixture.cpp DEPS metricsfm_segment metricsfm_align metricsfm_synth)

# Benchmark (not a test): bench/segment_throughput.sh runs it.
add_executable(bench_segment bench_segment.cpp)
target_compile_options(bench_segment PRIVATE ${METRICSFM_WARNINGS})
target_include_directories(bench_segment SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(bench_segment PRIVATE metricsfm_segment metricsfm_align metricsfm_synth
  ${PCL_COMMON_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_FILTERS_LIBRARIES} ${PCL_FEATURES_LIBRARIES}
  ${PCL_SEGMENTATION_LIBRARIES})
