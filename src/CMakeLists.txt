# One static library per folder; dependencies point down only (docs/design.md):
#   common <- io <- stages (estimators) <- pipeline (workspace, colmap runner, controllers) <- cli.
# tools/check_architecture.sh checks that every include is declared here.
metricsfm_add_stage(common SOURCES common/error.cpp common/progress.cpp common/similarity.cpp common/threads.cpp
                                   common/options.cpp common/temp_files.cpp common/peak_memory.cpp
  DEPS Eigen3::Eigen Threads::Threads)

metricsfm_add_stage(io
  SOURCES io/atomic_file.cpp io/camera_models.cpp io/reconstruction.cpp io/model_binary.cpp
          io/model_text.cpp io/database.cpp io/json.cpp io/ply.cpp io/ply_write.cpp io/point_cloud.cpp io/pcd.cpp io/pcd_read.cpp io/las.cpp
  DEPS metricsfm_common Eigen3::Eigen SQLite::SQLite3 nlohmann_json::nlohmann_json)
# PCL is only needed by pcd.cpp; keep its include paths off the rest of the tree.
target_include_directories(metricsfm_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(metricsfm_io PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES})

metricsfm_add_stage(ingest SOURCES ingest/images.cpp ingest/image_check.cpp ingest/heif_image.cpp ingest/staging.cpp
                            ingest/video.cpp
  DEPS metricsfm_io metricsfm_common opencv_core opencv_imgcodecs opencv_imgproc opencv_videoio opencv_video exiv2lib
       heif)
metricsfm_add_stage(features SOURCES features/sift.cpp
  DEPS metricsfm_io metricsfm_common opencv_core opencv_imgcodecs opencv_imgproc opencv_features2d Threads::Threads)
metricsfm_add_stage(sfm SOURCES sfm/matching.cpp sfm/descriptor_dots.cpp sfm/vocabulary.cpp sfm/retrieval.cpp sfm/model_join.cpp
  DEPS metricsfm_io metricsfm_common opencv_core opencv_calib3d Threads::Threads)

metricsfm_add_stage(synth
  SOURCES synth/layout.cpp synth/layout_builder.cpp synth/furniture.cpp synth/camera_path.cpp synth/textures.cpp synth/tracer.cpp synth/render.cpp
          synth/scan.cpp synth/dataset.cpp synth/scene_rays.cpp synth/flat.cpp synth/flat_path.cpp
  DEPS metricsfm_geometry metricsfm_io metricsfm_common nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs
       opencv_videoio Threads::Threads)

foreach(folder geometry dense segment align scale refine measure floorplan eval batch report pipeline)
  add_subdirectory(${folder})
endforeach()

metricsfm_add_stage(cli SOURCES cli/app.cpp cli/cmd_pipeline.cpp cli/cmd_scale.cpp cli/cmd_evaluate.cpp cli/cmd_tools.cpp
                         cli/cmd_synth.cpp cli/cmd_batch.cpp
  DEPS metricsfm_pipeline metricsfm_synth metricsfm_eval metricsfm_io metricsfm_common CLI11::CLI11)
add_executable(metricsfm cli/main.cpp)
target_compile_options(metricsfm PRIVATE ${METRICSFM_WARNINGS})
target_link_libraries(metricsfm PRIVATE metricsfm_cli)
set_target_properties(metricsfm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
