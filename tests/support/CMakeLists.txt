# The one library the tests (and the benchmarks under bench/) share: temp dirs, data and colmap
# checks, synthetic rooms and their truth, random transforms, scoring of dense clouds, Chromium.
add_library(metricsfm_test_support STATIC
  box_room.cpp chromium.cpp cli.cpp demo_room.cpp dense_score.cpp metric_case.cpp random_transforms.cpp
  scene_segments.cpp similarity_fit.cpp slurm.cpp synth_room.cpp test_util.cpp truth_model.cpp)
target_compile_options(metricsfm_test_support PRIVATE ${METRICSFM_WARNINGS})
# Tests include the helpers as "support/<name>.hpp".
target_include_directories(metricsfm_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(metricsfm_test_support
  PUBLIC metricsfm_pipeline metricsfm_geometry metricsfm_synth metricsfm_align metricsfm_segment metricsfm_scale metricsfm_refine
         metricsfm_io GTest::gtest
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc)
target_compile_definitions(metricsfm_test_support PUBLIC
  METRICSFM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  METRICSFM_BINARY="$<TARGET_FILE:metricsfm>")
