# libFuzzer targets, one per reader. Configure a separate build with clang:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DMETRICSFM_FUZZ=ON
# bench/fuzz.sh does this and runs each target.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE metricsfm_io)

foreach(target cameras_bin images_bin points3d_bin model_text ply xyz pcd database)
  string(TOUPPER ${target} upper)
  add_executable(fuzz_${target} fuzz_readers.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE FUZZ_${upper})
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(fuzz_${target} PRIVATE metricsfm_io)
endforeach()
