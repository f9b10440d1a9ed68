#include "support/test_util.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"

namespace metricsfm::test {

bool ColmapAvailable() {
  try {
    ColmapRunner::Locate("");
    return true;
  } catch (const Error&) {
    return false;
  }
}

bool RunningInCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

void PrepareStrechaImages(const std::filesystem::path& src, const std::filesystem::path& dst, int n, int width) {
  std::filesystem::create_directories(dst);
  for (int i = 0; i < n; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.jpg", i);
    const cv::Mat img = cv::imread((src / name).string());
    if (img.empty()) throw Error(ErrorKind::kBadInput, (src / name).string() + ": not readable");
    const double scale = static_cast<double>(width) / img.cols;
    cv::Mat small;
    cv::resize(img, small, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::imwrite((dst / (std::string(name, 4) + ".png")).string(), small);
  }
}

}  // namespace metricsfm::test
