# The workspace, its artifacts, the colmap runner and one controller per stage.
metricsfm_add_stage(pipeline
  SOURCES workspace.cpp workspace_lease.cpp ingest_list.cpp aligned_artifacts.cpp transform_artifact.cpp colmap_runner.cpp evaluate_stage.cpp
          sparse_stage.cpp sparse_mapping.cpp sparse_join.cpp retrieval_matching.cpp dense_stage.cpp align_stage.cpp scale_stage.cpp report_stage.cpp
          measure_stage.cpp room_artifact.cpp batch_plan.cpp batch_task.cpp batch_status.cpp batch_engines.cpp
          mesh_stage.cpp sparse_models_artifact.cpp
  DEPS metricsfm_geometry metricsfm_ingest metricsfm_features metricsfm_sfm metricsfm_dense metricsfm_align metricsfm_segment metricsfm_batch metricsfm_floorplan
       metricsfm_scale metricsfm_refine metricsfm_measure metricsfm_eval metricsfm_report metricsfm_io metricsfm_common
       nlohmann_json::nlohmann_json Threads::Threads)
