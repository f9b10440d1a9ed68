# Evaluation against laser scans and reference poses; registration and the k-d tree come from
# metricsfm_geometry.
metricsfm_add_stage(eval
  SOURCES reference_io.cpp reference_poses.cpp distances.cpp robust_size.cpp
          load_inputs.cpp evaluate_inputs.cpp scoring.cpp write_outputs.cpp evaluate.cpp
  DEPS metricsfm_geometry metricsfm_common metricsfm_io metricsfm_report nlohmann_json::nlohmann_json Threads::Threads)
