#include "test_util.hpp"

#include "metricsfm/error.hpp"
#include "metricsfm/sfm/colmap_runner.hpp"

namespace metricsfm::test {

bool ColmapAvailable() {
  try {
    ColmapRunner::Locate("");
    return true;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace metricsfm::test
