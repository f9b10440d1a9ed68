# Evaluation against laser scans and reference poses.
metricsfm_add_stage(eval
  SOURCES reference_io.cpp reference_poses.cpp distances.cpp registration.cpp
          load_inputs.cpp evaluate_inputs.cpp scoring.cpp write_outputs.cpp evaluate.cpp
  DEPS metricsfm_io metricsfm_report nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(metricsfm_eval SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(metricsfm_eval PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
                      ${PCL_FEATURES_LIBRARIES} ${PCL_REGISTRATION_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES})
