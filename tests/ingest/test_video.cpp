#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/ingest.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

// A camera panning over a textured picture, 2 px per frame; every third frame motion-blurred.
void PanningVideo(const fs::path& path, int frames, bool blur_some) {
  cv::Mat texture(480, 1400, CV_8UC3);
  cv::theRNG().state = 5;
  cv::randu(texture, 0, 255);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 2.0);
  cv::VideoWriter out(path.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30, cv::Size(320, 240));
  ASSERT_TRUE(out.isOpened());
  for (int i = 0; i < frames; ++i) {
    cv::Mat f;
    cv::resize(texture(cv::Rect(2 * i, 0, 640, 480)), f, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
    if (blur_some && i % 3 == 1) cv::blur(f, f, cv::Size(15, 1));
    out.write(f);
  }
}

double LaplacianVariance(const cv::Mat& img) {
  cv::Mat gray, lap;
  cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
  cv::Laplacian(gray, lap, CV_64F);
  cv::Scalar m, s;
  cv::meanStdDev(lap, m, s);
  return s[0] * s[0];
}

}  // namespace

TEST(Video, KeyframesByMotionNamedByTimestamp) {
  test::TempDir dir;
  PanningVideo(dir / "pan.mp4", 120, false);
  const VideoSummary s = ExtractKeyframes(dir / "pan.mp4", dir / "frames");
  EXPECT_EQ(s.frames_read, 120);
  EXPECT_NEAR(s.fps, 30, 0.01);
  EXPECT_GE(s.keyframes, 4);
  EXPECT_LE(s.keyframes, 120 / 3) << "at most a third of the frames";
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "frames")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  ASSERT_EQ(static_cast<int>(names.size()), s.keyframes);
  EXPECT_EQ(names.front(), "000000.000.jpg");
  // Name order is time order, and the spacing follows the motion (1 px per frame at 320 wide).
  const double t1 = std::stod(names[1]);
  EXPECT_GT(t1, 0.2);
  EXPECT_LT(t1, 1.0);
}

TEST(Video, BlurredFramesArePassedOver) {
  test::TempDir dir;
  PanningVideo(dir / "pan.mp4", 120, true);
  ExtractKeyframes(dir / "pan.mp4", dir / "frames");
  // Reference sharpness of a sharp and a blurred frame of the same video.
  cv::VideoCapture cap((dir / "pan.mp4").string());
  cv::Mat f0, f1;
  cap.read(f0);
  cap.read(f1);
  const double sharp = LaplacianVariance(f0), blurred = LaplacianVariance(f1);
  ASSERT_LT(blurred, 0.6 * sharp);
  for (const auto& e : fs::directory_iterator(dir / "frames"))
    EXPECT_GT(LaplacianVariance(cv::imread(e.path().string())), 0.5 * (sharp + blurred)) << e.path().filename() << " is a blurred frame";
}

TEST(Video, CapThinsEvenly) {
  test::TempDir dir;
  PanningVideo(dir / "pan.mp4", 120, false);
  VideoOptions o;
  o.max_frames = 3;
  EXPECT_EQ(ExtractKeyframes(dir / "pan.mp4", dir / "frames", o).keyframes, 3);
  EXPECT_TRUE(fs::exists(dir / "frames" / "000000.000.jpg")) << "the first frame is kept";
}

TEST(Video, BadVideos) {
  test::TempDir dir;
  std::ofstream(dir / "text.mp4") << "not a video at all";
  EXPECT_NE(test::ErrorMessage([&] { ExtractKeyframes(dir / "text.mp4", dir / "f"); }).find("text.mp4"), std::string::npos);
  EXPECT_NE(test::ErrorMessage([&] { ExtractKeyframes(dir / "none.mp4", dir / "f"); }).find("no such video file"), std::string::npos);
  // A camera that never moves gives one keyframe: refused.
  {
    cv::VideoWriter out((dir / "still.mp4").string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30, cv::Size(160, 120));
    cv::Mat f(120, 160, CV_8UC3);
    cv::randu(f, 0, 255);
    for (int i = 0; i < 30; ++i) out.write(f);
  }
  EXPECT_NE(test::ErrorMessage([&] { ExtractKeyframes(dir / "still.mp4", dir / "f"); }).find("fewer than two keyframes"),
            std::string::npos);
}
