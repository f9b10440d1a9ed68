# The furniture priors table is compiled in, so the binary needs no data files at run time;
# editing datasets/furniture_priors.json re-runs the configure step.
set(METRICSFM_PRIORS_FILE ${PROJECT_SOURCE_DIR}/datasets/furniture_priors.json)
file(READ ${METRICSFM_PRIORS_FILE} METRICSFM_PRIORS_JSON)
configure_file(bundled_priors.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/bundled_priors.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${METRICSFM_PRIORS_FILE})

metricsfm_add_stage(scale
  SOURCES priors.cpp estimator.cpp mixture.cpp room_cues.cpp combine.cpp scale_options.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/bundled_priors.cpp
  DEPS metricsfm_segment metricsfm_io metricsfm_common nlohmann_json::nlohmann_json Eigen3::Eigen)
