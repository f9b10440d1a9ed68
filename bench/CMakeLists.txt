# Benchmarks: programs that print figures for docs/benchmarks.md. They are not tests.
add_executable(bench_ply_throughput ply_throughput.cpp)
target_compile_options(bench_ply_throughput PRIVATE ${METRICSFM_WARNINGS})
target_include_directories(bench_ply_throughput SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(bench_ply_throughput PRIVATE metricsfm_io ${PCL_IO_LIBRARIES})
