cmake_minimum_required(VERSION 3.22)
project(metricsfm VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the pipeline is numeric and the tests run real reconstructions.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2 (as Debian builds), not CMake's -O3: an incremental -O3 build of the scale command once
# crashed; clean -O3 -g -DNDEBUG and ASan builds do not reproduce it (likely objects left stale
# by headers edited during a build). Go back to -O3 once a clean -O3 Release passes the suite.
string(REPLACE "-O3" "-O2" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
string(REPLACE "-O3" "-O2" CMAKE_C_FLAGS_RELEASE "${CMAKE_C_FLAGS_RELEASE}")
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(METRICSFM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(METRICSFM_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(METRICSFM_FUZZ "Build libFuzzer targets (needs clang)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio features2d calib3d video)
find_package(Ceres 2 REQUIRED)
# Debian's VTK (pulled in by PCL io) names MPI::MPI_C in its link interface: find MPI first.
find_package(MPI QUIET COMPONENTS C)
find_package(PCL 1.12 REQUIRED COMPONENTS common io kdtree search filters features sample_consensus segmentation surface registration)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(exiv2 REQUIRED)
find_package(libheif REQUIRED)
find_package(Threads REQUIRED)
if(METRICSFM_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# Warnings apply to our own code only; third-party headers are included as SYSTEM.
set(METRICSFM_WARNINGS -Wall -Wextra -Wpedantic)
# GCC 12 reports a false -Wrestrict inside libstdc++ for `"literal" + std::string` at -O2
# (GCC bug 105329, fixed in GCC 13); it is not about our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND METRICSFM_WARNINGS -Wno-restrict)
endif()

# metricsfm_add_stage(NAME SOURCES... [DEPS targets...])
function(metricsfm_add_stage name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(metricsfm_${name} STATIC ${ARG_SOURCES})
  target_include_directories(metricsfm_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_compile_options(metricsfm_${name} PRIVATE ${METRICSFM_WARNINGS})
  target_link_libraries(metricsfm_${name} PUBLIC ${ARG_DEPS})
endfunction()

if(METRICSFM_FUZZ)
  # Instrument all our code for coverage and AddressSanitizer; the fuzz binaries link libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address)
  set(METRICSFM_BUILD_TESTS OFF)
  set(METRICSFM_BUILD_BENCH OFF)
endif()

add_subdirectory(src)
if(METRICSFM_FUZZ)
  add_subdirectory(bench/fuzz)
endif()

if(METRICSFM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(METRICSFM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

install(TARGETS metricsfm RUNTIME DESTINATION bin)
install(FILES datasets/furniture_priors.json DESTINATION share/metricsfm OPTIONAL)
