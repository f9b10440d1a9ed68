include(GoogleTest)

# One support library for every test (and the benchmarks under bench/ that score synthetic rooms).
add_subdirectory(support)

# The house against its plan: includes follow the declared dependencies (docs/design.md).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Architecture.IncludesFollowDeclaredDependencies
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_architecture.py ${PROJECT_SOURCE_DIR})
add_test(NAME Architecture.CheckReportsPlantedViolations COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_architecture_selftest.sh)

# metricsfm_add_test(NAME SOURCES... [DEPS ...] [PROPERTIES ...]): PROPERTIES go to every test found in it.
function(metricsfm_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${METRICSFM_WARNINGS})
  target_link_libraries(${name} PRIVATE metricsfm_test_support GTest::gtest_main ${ARG_DEPS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${ARG_PROPERTIES})
endfunction()

# The tree mirrors src/: tests/<folder>/ tests src/<folder>/.
foreach(folder common io ingest features sfm synth cli dense align segment scale refine measure floorplan eval batch report)
  add_subdirectory(${folder})
endforeach()
