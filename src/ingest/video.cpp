// Keyframes from a video. Motion is measured by tracking corners (pyramidal Lucas-Kanade) from
// the last keyframe on a reduced grey image; when they have moved far enough, the sharpest of
// the next few frames becomes the keyframe, so motion-blurred frames are passed over.
#include <algorithm>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <opencv2/videoio.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/ingest.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/progress.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

constexpr int kTrackWidth = 480;  // tracking resolution: enough for motion, cheap

double Sharpness(const cv::Mat& gray) {
  cv::Mat lap;
  cv::Laplacian(gray, lap, CV_64F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(lap, mean, stddev);
  return stddev[0] * stddev[0];
}

struct Candidate {
  cv::Mat color;
  cv::Mat small;
  double timestamp = 0;
  double sharpness = 0;
};

std::string FrameName(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%010.3f.jpg", t);
  return buf;
}

}  // namespace

VideoSummary ExtractKeyframes(const fs::path& video, const fs::path& frames_dir, const VideoOptions& opt) {
  if (!fs::is_regular_file(video)) ThrowBadInput(video.string(), "", "no such video file");
  cv::VideoCapture cap(video.string(), cv::CAP_FFMPEG);
  if (!cap.isOpened()) ThrowBadInput(video.string(), "", "cannot open as a video (OpenCV's FFmpeg backend does not decode it)");
  cap.set(cv::CAP_PROP_ORIENTATION_AUTO, 1);  // honour phones' rotation metadata
  VideoSummary summary;
  summary.fps = cap.get(cv::CAP_PROP_FPS);
  const double total = cap.get(cv::CAP_PROP_FRAME_COUNT);

  fs::remove_all(frames_dir);
  fs::create_directories(frames_dir);
  std::vector<std::string> written;
  auto keep = [&](const Candidate& c) {
    const std::string name = FrameName(c.timestamp);
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", c.color, jpeg, {cv::IMWRITE_JPEG_QUALITY, opt.jpeg_quality});
    WriteFileAtomically(frames_dir / name, [&](std::ofstream& out) {
      out.write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size()));
    });
    written.push_back(name);
  };

  Progress progress("video", total > 0 ? static_cast<std::size_t>(total) : 0);
  cv::Mat frame, gray, key_small;
  std::vector<cv::Point2f> key_points;
  std::vector<Candidate> window;  // frames after a trigger, waiting for the sharpest
  bool triggered = false;
  auto choose = [&]() {
    const auto best = std::max_element(window.begin(), window.end(),
                                       [](const Candidate& a, const Candidate& b) { return a.sharpness < b.sharpness; });
    keep(*best);
    key_small = best->small;
    cv::goodFeaturesToTrack(key_small, key_points, 400, 0.01, 8);
    window.clear();
    triggered = false;
  };
  while (cap.read(frame)) {
    if (frame.empty()) break;
    ++summary.frames_read;
    progress.Advance();
    Candidate c;
    c.timestamp = cap.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    if (summary.frames_read > 1 && c.timestamp <= 0 && summary.fps > 0) c.timestamp = (summary.frames_read - 1) / summary.fps;
    summary.duration_s = c.timestamp;
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    const double scale = std::min(1.0, static_cast<double>(kTrackWidth) / gray.cols);
    cv::resize(gray, c.small, cv::Size(), scale, scale, cv::INTER_AREA);
    c.sharpness = Sharpness(c.small);
    c.color = frame.clone();
    if (key_small.empty()) {  // the first frame starts the sequence
      window.push_back(std::move(c));
      choose();
      continue;
    }
    if (!triggered) {
      // How far have the keyframe's corners moved, and how many are still tracked?
      std::vector<cv::Point2f> moved;
      std::vector<uchar> status;
      std::vector<float> err;
      bool due = key_points.size() < 20;
      if (!due) {
        cv::calcOpticalFlowPyrLK(key_small, c.small, key_points, moved, status, err);
        std::vector<float> shifts;
        for (std::size_t k = 0; k < status.size(); ++k)
          if (status[k]) shifts.push_back(static_cast<float>(cv::norm(moved[k] - key_points[k])));
        if (shifts.size() < opt.min_tracked * static_cast<double>(key_points.size())) {
          due = true;
        } else {
          std::nth_element(shifts.begin(), shifts.begin() + static_cast<long>(shifts.size() / 2), shifts.end());
          due = shifts[shifts.size() / 2] > opt.min_motion * c.small.cols;
        }
      }
      triggered = due;
    }
    if (triggered) {
      window.push_back(std::move(c));
      if (static_cast<int>(window.size()) >= opt.sharpness_window) choose();
    }
  }
  if (!window.empty()) choose();
  progress.Finish();
  if (summary.frames_read == 0) ThrowBadInput(video.string(), "", "no frame could be decoded");
  // Cap: thin evenly, keeping the first and the last.
  if (static_cast<int>(written.size()) > opt.max_frames && opt.max_frames >= 2) {
    std::vector<std::string> kept;
    for (int i = 0; i < opt.max_frames; ++i)
      kept.push_back(written[static_cast<std::size_t>(std::lround(i * (written.size() - 1.0) / (opt.max_frames - 1)))]);
    for (const auto& n : written)
      if (std::find(kept.begin(), kept.end(), n) == kept.end()) fs::remove(frames_dir / n);
    written = kept;
  }
  summary.keyframes = static_cast<int>(written.size());
  if (summary.keyframes < 2)
    ThrowBadInput(video.string(), "", "fewer than two keyframes: the camera hardly moves in " + std::to_string(summary.frames_read) + " frames");
  return summary;
}

}  // namespace metricsfm

namespace metricsfm {

void VideoOptions::Check() const {
  CheckRange("VideoOptions.min_motion", min_motion, 0.0, 1.0);
  CheckRange("VideoOptions.min_tracked", min_tracked, 0.0, 1.0);
  CheckRange("VideoOptions.sharpness_window", sharpness_window, 1, 1000);
  CheckRange("--max-keyframes", max_frames, 3, 1000000);  // the only video option with a flag
  CheckRange("VideoOptions.jpeg_quality", jpeg_quality, 1, 100);
}

OptionList VideoOptions::ToList() const {
  OptionList l;
  l.Add("min_motion", min_motion).Add("min_tracked", min_tracked).Add("sharpness_window", sharpness_window);
  l.Add("max_frames", max_frames).Add("jpeg_quality", jpeg_quality);
  return l;
}

}  // namespace metricsfm
