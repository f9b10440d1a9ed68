include(GoogleTest)

add_library(metricsfm_test_util STATIC test_util.cpp sfm_fixture.cpp)
target_link_libraries(metricsfm_test_util PUBLIC metricsfm_pipeline GTest::gtest opencv_core opencv_imgcodecs opencv_imgproc opencv_features2d)
target_compile_definitions(metricsfm_test_util PUBLIC
  METRICSFM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  METRICSFM_BINARY="$<TARGET_FILE:metricsfm>")

# metricsfm_add_test(NAME SOURCES... [DEPS ...])
function(metricsfm_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${METRICSFM_WARNINGS})
  target_link_libraries(${name} PRIVATE metricsfm_test_util GTest::gtest_main ${ARG_DEPS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

metricsfm_add_test(test_common SOURCES common/test_progress.cpp)
metricsfm_add_test(test_io SOURCES io/test_camera_models.cpp io/test_model_io.cpp io/test_database.cpp
                               io/test_point_cloud.cpp DEPS ${PCL_IO_LIBRARIES})
target_include_directories(test_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
metricsfm_add_test(test_ingest SOURCES ingest/test_ingest.cpp ingest/test_video.cpp DEPS metricsfm_ingest opencv_imgproc opencv_videoio)
metricsfm_add_test(test_features SOURCES features/test_features.cpp DEPS metricsfm_features opencv_imgproc)
metricsfm_add_test(test_sfm SOURCES sfm/test_colmap_runner.cpp sfm/test_colmap_interop.cpp sfm/test_reconstruct.cpp
                           sfm/test_matching.cpp
                   DEPS metricsfm_synth opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d opencv_videoio)
metricsfm_add_test(test_synth SOURCES synth/test_synth.cpp DEPS metricsfm_synth)
metricsfm_add_test(test_cli SOURCES cli/test_cli.cpp DEPS nlohmann_json::nlohmann_json)
add_dependencies(test_cli metricsfm)

# Tests of the later stages live beside their sources' names: tests/<stage>/CMakeLists.txt.
foreach(stage dense align segment scale refine eval report)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
  endif()
endforeach()
