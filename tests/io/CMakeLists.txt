metricsfm_add_test(test_io SOURCES test_camera_models.cpp test_model_io.cpp test_database.cpp test_point_cloud.cpp test_las.cpp
                   DEPS metricsfm_eval ${PCL_IO_LIBRARIES})
target_include_directories(test_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
