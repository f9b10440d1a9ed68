metricsfm_add_test(test_refine
  SOURCES test_refine.cpp test_metric.cpp metric_fixture.cpp ../scale/scene_segments.cpp
  DEPS metricsfm_refine metricsfm_synth ${PCL_IO_LIBRARIES})
target_include_directories(test_refine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../scale)
