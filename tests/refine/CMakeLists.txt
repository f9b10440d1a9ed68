metricsfm_add_test(test_refine
  SOURCES test_refine.cpp test_metric.cpp metric_fixture.cpp ../scale/scene_segments.cpp
  DEPS metricsfm_refine metricsfm_synth ${PCL_IO_LIBRARIES})
target_include_directories(test_refine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../scale)

# Benchmark (not a ctest test): bench/scale_synth.sh runs it.
add_executable(bench_scale_synth bench_scale_synth.cpp metric_fixture.cpp ../scale/scene_segments.cpp)
target_compile_options(bench_scale_synth PRIVATE ${METRICSFM_WARNINGS})
target_include_directories(bench_scale_synth PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../scale)
target_link_libraries(bench_scale_synth PRIVATE metricsfm_refine metricsfm_geometry metricsfm_synth)
