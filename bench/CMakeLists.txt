# Benchmarks: programs that print figures for docs/benchmarks.md. They are not tests.
add_executable(bench_ply_throughput ply_throughput.cpp)
target_compile_options(bench_ply_throughput PRIVATE ${METRICSFM_WARNINGS})
target_include_directories(bench_ply_throughput SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(bench_ply_throughput PRIVATE metricsfm_io ${PCL_IO_LIBRARIES})

# Nearest-neighbour distances, 1 M against 1 M points (bench/eval_distances.sh).
add_executable(bench_eval_distances bench_distances.cpp)
target_compile_options(bench_eval_distances PRIVATE ${METRICSFM_WARNINGS})
target_link_libraries(bench_eval_distances PRIVATE metricsfm_eval)

# Plane segmentation throughput against PCL (bench/segment_throughput.sh).
add_executable(bench_segment bench_segment.cpp)
target_compile_options(bench_segment PRIVATE ${METRICSFM_WARNINGS})
target_include_directories(bench_segment SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(bench_segment PRIVATE metricsfm_segment metricsfm_align metricsfm_synth
  ${PCL_COMMON_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_FILTERS_LIBRARIES} ${PCL_FEATURES_LIBRARIES}
  ${PCL_SEGMENTATION_LIBRARIES})

# The two that score synthetic rooms use the tests' support library (built with the tests).
if(TARGET metricsfm_test_support)
  # Dense accuracy and completeness on a synthetic room (bench/dense_synth.sh).
  add_executable(bench_dense bench_dense.cpp)
  target_compile_options(bench_dense PRIVATE ${METRICSFM_WARNINGS})
  target_link_libraries(bench_dense PRIVATE metricsfm_dense metricsfm_test_support)

  # The metric scale on synthetic rooms (bench/scale_synth.sh).
  add_executable(bench_scale_synth bench_scale_synth.cpp)
  target_compile_options(bench_scale_synth PRIVATE ${METRICSFM_WARNINGS})
  target_link_libraries(bench_scale_synth PRIVATE metricsfm_refine metricsfm_synth metricsfm_test_support)

  # The scale corpus: every room kind, scan and scan + cameras, against the oracle (bench/scale_corpus.sh).
  add_executable(bench_scale_corpus bench_scale_corpus.cpp)
  target_compile_options(bench_scale_corpus PRIVATE ${METRICSFM_WARNINGS})
  target_link_libraries(bench_scale_corpus PRIVATE metricsfm_refine metricsfm_synth metricsfm_test_support)
endif()

# The CLI fuzzer (bench/fuzz.sh cli): random argument vectors through the real parser.
add_executable(fuzz_cli fuzz_cli.cpp)
target_compile_options(fuzz_cli PRIVATE ${METRICSFM_WARNINGS})
target_link_libraries(fuzz_cli PRIVATE metricsfm_cli)
