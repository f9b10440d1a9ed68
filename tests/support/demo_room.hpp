// The demo room (synth seed 1, preset demo: 30 images) reconstructed once for every CLI test
// process: `reconstruct`, then `run` on the same workspace, which resumes the sparse and dense
// stages and adds the metric model. Under ctest, tests/cli/CMakeLists.txt makes its folder a
// fixture (METRICSFM_CLI_SHARED) that one setup test builds; run by hand, each process builds
// its own in a temporary folder removed at exit. Tests read it or work on copies.
#pragma once

#include <filesystem>

#include "support/cli.hpp"
#include "support/test_util.hpp"

namespace metricsfm::test {

struct Demo {
  std::filesystem::path scene, ws;
  CliResult reconstruct, run;  // exit codes and output, kept in steps.json for every process
  bool metric_after_reconstruct = false;
};

const Demo& SharedDemo();

}  // namespace metricsfm::test

// The shared demo, asserting that its reconstruction and run succeeded.
#define METRICSFM_REQUIRE_DEMO(var)                                   \
  METRICSFM_REQUIRE_COLMAP();                                         \
  const ::metricsfm::test::Demo& var = ::metricsfm::test::SharedDemo(); \
  ASSERT_EQ(var.reconstruct.rc, 0) << var.reconstruct.out;            \
  ASSERT_EQ(var.run.rc, 0) << var.run.out
