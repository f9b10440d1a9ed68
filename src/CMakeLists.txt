# One static library per stage; the metricsfm program links them and adds no algorithms.
metricsfm_add_stage(common SOURCES common/error.cpp common/progress.cpp common/similarity.cpp common/threads.cpp
  DEPS Eigen3::Eigen Threads::Threads)

metricsfm_add_stage(io
  SOURCES io/atomic_file.cpp io/camera_models.cpp io/reconstruction.cpp io/model_binary.cpp
          io/model_text.cpp io/database.cpp io/json.cpp io/ply.cpp io/point_cloud.cpp io/pcd.cpp io/pcd_read.cpp io/workspace.cpp
  DEPS metricsfm_common Eigen3::Eigen SQLite::SQLite3 nlohmann_json::nlohmann_json)
# PCL is only needed by pcd.cpp; keep its include paths off the rest of the tree.
target_include_directories(metricsfm_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(metricsfm_io PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES})

metricsfm_add_stage(ingest SOURCES ingest/images.cpp ingest/video.cpp
  DEPS metricsfm_io opencv_core opencv_imgcodecs opencv_imgproc opencv_videoio opencv_video exiv2lib)
metricsfm_add_stage(features SOURCES features/sift.cpp
  DEPS metricsfm_io opencv_core opencv_imgcodecs opencv_imgproc opencv_features2d Threads::Threads)
metricsfm_add_stage(sfm SOURCES sfm/colmap_runner.cpp sfm/matching.cpp sfm/reconstruct.cpp
  DEPS metricsfm_io metricsfm_ingest metricsfm_features opencv_core opencv_calib3d Threads::Threads)

metricsfm_add_stage(synth
  SOURCES synth/layout.cpp synth/camera_path.cpp synth/textures.cpp synth/tracer.cpp synth/render.cpp
          synth/scan.cpp synth/dataset.cpp
  DEPS metricsfm_io nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_videoio Threads::Threads)

# Geometry shared by several stages (align, segment, eval); PCL stays inside it.
add_subdirectory(geometry)

# Stages added one issue at a time; each folder's CMakeLists.txt declares its library
# metricsfm_<stage> with metricsfm_add_stage, and the metricsfm program links it.
set(METRICSFM_LATER_STAGES dense align segment scale refine eval report)
set(METRICSFM_CLI_STAGES "")
foreach(stage ${METRICSFM_LATER_STAGES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
    list(APPEND METRICSFM_CLI_STAGES metricsfm_${stage})
  endif()
endforeach()

add_executable(metricsfm cli/main.cpp cli/cmd_pipeline.cpp cli/cmd_scale.cpp cli/cmd_evaluate.cpp cli/cmd_tools.cpp
                         cli/cmd_synth.cpp)
target_compile_options(metricsfm PRIVATE ${METRICSFM_WARNINGS})
target_link_libraries(metricsfm PRIVATE metricsfm_io metricsfm_sfm metricsfm_synth ${METRICSFM_CLI_STAGES} CLI11::CLI11)
set_target_properties(metricsfm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
