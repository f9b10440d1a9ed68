metricsfm_add_test(test_sfm SOURCES test_colmap_runner.cpp test_colmap_interop.cpp test_reconstruct.cpp test_matching.cpp test_retrieval.cpp
                   test_sparse_models.cpp test_model_join.cpp
                   DEPS metricsfm_synth exiv2lib opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d opencv_videoio)
