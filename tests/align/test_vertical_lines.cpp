// Up from the images' vertical edges, on images drawn from known 3D segments: plumb edges among
// level and slanted ones, seen by pitched and rolled cameras through a distorting lens.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "metricsfm/align.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/progress.hpp"
#include "support/synth_room.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;

namespace {

constexpr double kDeg = M_PI / 180.0;

struct Scene {
  Reconstruction model;
  Eigen::Vector3d up;
};

// Six cameras in a 6 x 5 m room whose up is tilted off the model's z; edges: `vertical` plumb
// ones (door frames, corners), 40 level ones and 10 slanted ones, drawn as dark
// 3-pixel strokes through a SIMPLE_RADIAL lens (k = -0.08), so that straight edges bend.
Scene DrawScene(const std::filesystem::path& dir, int vertical, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  Scene s;
  // The model frame: the room's frame turned by 20 degrees about a skew axis.
  const Eigen::Matrix3d room_to_model = Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  s.up = room_to_model * Eigen::Vector3d::UnitZ();
  Camera cam;
  cam.camera_id = 1;
  cam.model = CameraModelId::kSimpleRadial;
  cam.width = 800;
  cam.height = 600;
  cam.params = {700, 400, 300, -0.08};
  s.model.cameras[1] = cam;

  struct Edge {
    Eigen::Vector3d a, b;
  };
  std::vector<Edge> edges;  // room frame, metres
  for (int i = 0; i < vertical; ++i) {
    const Eigen::Vector3d p(U(rng) * 6, U(rng) * 5, U(rng) * 0.8);
    edges.push_back({p, p + Eigen::Vector3d(0, 0, 0.6 + U(rng) * 1.4)});
  }
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d p(U(rng) * 6, U(rng) * 5, U(rng) * 2.5);
    const double th = U(rng) * M_PI;
    edges.push_back({p, p + (0.5 + U(rng)) * Eigen::Vector3d(std::cos(th), std::sin(th), 0)});
  }
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d p(U(rng) * 6, U(rng) * 5, U(rng) * 2.5);
    const Eigen::Vector3d d = Eigen::Vector3d(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5).normalized();
    edges.push_back({p, p + 0.8 * d});
  }

  for (std::uint32_t id = 1; id <= 6; ++id) {
    // Camera at 1.5 m near the room's middle, turned to face a wall, pitched 10-30 degrees
    // down, rolled up to 4 degrees.
    const double yaw = (id - 1) * 60 * kDeg, pitch = (10 + 20 * U(rng)) * kDeg, roll = (U(rng) - 0.5) * 8 * kDeg;
    const Eigen::Vector3d centre(3 + 0.5 * (U(rng) - 0.5), 2.5 + 0.5 * (U(rng) - 0.5), 1.5);
    const Eigen::Vector3d fwd(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch), -std::sin(pitch));
    const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d down = fwd.cross(right);
    Eigen::Matrix3d cam_to_room;
    cam_to_room << right, down, fwd;
    cam_to_room = cam_to_room * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Matrix3d R = (room_to_model * cam_to_room).transpose();  // model to camera
    Image im;
    im.image_id = id;
    im.camera_id = 1;
    im.name = "img" + std::to_string(id) + ".png";
    const Eigen::Quaterniond q(R);
    im.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    im.tvec = -R * (room_to_model * centre);
    s.model.images[id] = im;

    cv::Mat img(600, 800, CV_8UC1, cv::Scalar(200));
    for (const auto& e : edges) {
      std::vector<cv::Point> poly;
      for (int k = 0; k <= 100; ++k) {
        const Eigen::Vector3d pw = room_to_model * (e.a + (e.b - e.a) * (k / 100.0));
        const auto px = cam.Project(R * pw + im.tvec);
        if (!px || px->x() < -50 || px->y() < -50 || px->x() > 850 || px->y() > 650) continue;
        // COLMAP's pixel centres are at +0.5, OpenCV's drawing at integers; 4 bits of subpixel.
        poly.emplace_back(static_cast<int>(std::lround((px->x() - 0.5) * 16)), static_cast<int>(std::lround((px->y() - 0.5) * 16)));
      }
      if (poly.size() >= 2) cv::polylines(img, poly, false, cv::Scalar(40), 3, cv::LINE_AA, 4);
    }
    cv::imwrite((dir / im.name).string(), img);
  }
  return s;
}

}  // namespace

TEST(VerticalLines, PlumbEdgesGiveUpThroughADistortingLens) {
  Progress::SetEnabled(false);
  test::TempDir dir;
  const Scene s = DrawScene(dir.path(), 40, 7);
  // Start 3 degrees off, as the cameras' and planes' estimate may be on a real room.
  const Eigen::Vector3d start = Eigen::AngleAxisd(3 * kDeg, s.up.unitOrthogonal()) * s.up;
  const VerticalLines vl = UpFromVerticalLines(s.model, dir.path(), start, VerticalLinesOptions{});
  ASSERT_TRUE(vl.found) << vl.reason;
  std::printf("vertical lines: %zu of %zu segments, error %.4f deg, rms %.3f deg, sigma %.4f deg\n", vl.lines,
              vl.segments, test::AngleDeg(vl.up, s.up), vl.rms_deg, vl.sigma_deg);
  EXPECT_EQ(vl.images, 6u);
  EXPECT_GE(vl.lines, 40u);
  EXPECT_LT(test::AngleDeg(vl.up, s.up), 0.05) << "lines " << vl.lines << ", rms " << vl.rms_deg;
  EXPECT_GT(vl.sigma_deg, 0);
  EXPECT_LT(vl.sigma_deg, 0.1);
  // The sign follows the initial estimate.
  const VerticalLines down = UpFromVerticalLines(s.model, dir.path(), -start, VerticalLinesOptions{});
  ASSERT_TRUE(down.found);
  EXPECT_LT(test::AngleDeg(down.up, -s.up), 0.05);
}

TEST(VerticalLines, WithoutPlumbEdgesNothingIsClaimed) {
  Progress::SetEnabled(false);
  test::TempDir dir;
  const Scene s = DrawScene(dir.path(), 0, 8);
  VerticalLinesOptions o;
  const VerticalLines vl = UpFromVerticalLines(s.model, dir.path(), s.up, o);
  EXPECT_FALSE(vl.found);
  EXPECT_FALSE(vl.reason.empty());
}

TEST(VerticalLines, ImagesThatAreMissingOrOfAnotherSizeAreSkipped) {
  Progress::SetEnabled(false);
  test::TempDir dir;
  Scene s = DrawScene(dir.path(), 40, 9);
  std::filesystem::remove(dir.path() / "img1.png");
  cv::imwrite((dir.path() / "img2.png").string(), cv::Mat(300, 400, CV_8UC1, cv::Scalar(0)));
  const VerticalLines vl = UpFromVerticalLines(s.model, dir.path(), s.up, VerticalLinesOptions{});
  EXPECT_EQ(vl.images_read, 4u);
  ASSERT_TRUE(vl.found) << vl.reason;
  EXPECT_LT(test::AngleDeg(vl.up, s.up), 0.05);
  const VerticalLines none = UpFromVerticalLines(s.model, dir.path() / "nothing-here", s.up, VerticalLinesOptions{});
  EXPECT_FALSE(none.found);
  EXPECT_NE(none.reason.find("no image could be read"), std::string::npos) << none.reason;
}
