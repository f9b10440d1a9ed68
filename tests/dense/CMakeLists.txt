metricsfm_add_test(test_dense SOURCES test_dense.cpp test_mvs_units.cpp test_manhattan_walls.cpp test_inner_walls.cpp
                   test_view_selection.cpp test_window_ncc.cpp
                   DEPS metricsfm_dense metricsfm_synth opencv_core)
# The dense stage's own private headers (its units are tested directly).
target_include_directories(test_dense PRIVATE ${PROJECT_SOURCE_DIR}/src/dense)
