metricsfm_add_test(test_ingest SOURCES test_ingest.cpp test_video.cpp test_heif.cpp DEPS metricsfm_ingest opencv_imgproc opencv_videoio)
