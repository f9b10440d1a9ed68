// Gravity and floor on a real sparse reconstruction: the TUM fr3/long_office_household frames,
// reconstructed by the production pipeline and compared with the motion-capture frame (z up,
// floor near z = 0) after a similarity fit of the camera centres.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "metricsfm/align.hpp"
#include "metricsfm/io.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/pipeline/sparse_stage.hpp"
#include "support/similarity_fit.hpp"
#include "support/synth_room.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

// Motion-capture centres interpolated linearly to each frame's timestamp (the file name).
std::map<std::string, Eigen::Vector3d> GroundTruthCentres(const fs::path& dir) {
  std::vector<std::pair<double, Eigen::Vector3d>> poses;
  std::ifstream in(dir / "groundtruth.txt");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t, x, y, z;
    if (ss >> t >> x >> y >> z) poses.emplace_back(t, Eigen::Vector3d(x, y, z));
  }
  std::map<std::string, Eigen::Vector3d> out;
  for (const auto& e : fs::directory_iterator(dir / "rgb")) {
    const double t = std::stod(e.path().stem().string());
    auto it = std::lower_bound(poses.begin(), poses.end(), t,
                               [](const auto& p, double v) { return p.first < v; });
    if (it == poses.begin()) {
      out[e.path().filename().string()] = it->second;
    } else if (it == poses.end()) {
      out[e.path().filename().string()] = poses.back().second;
    } else {
      const auto& a = *(it - 1);
      const double w = (t - a.first) / (it->first - a.first);
      out[e.path().filename().string()] = (1 - w) * a.second + w * it->second;
    }
  }
  return out;
}

}  // namespace

TEST(AlignTum, UpAndFloorOfTheSparseModelAgainstMotionCapture) {
  METRICSFM_REQUIRE_COLMAP();
  METRICSFM_REQUIRE_SHARED_DATA(tum, "tum_fr3_long_office");
  Progress::SetEnabled(false);
  test::TempDir dir;
  SparseOptions opt;
  opt.images = tum / "rgb";
  Workspace ws(dir / "ws");
  RunSparse(opt, ws);
  const Reconstruction model = ReadModel(ws.sparse_model());
  std::map<std::string, Eigen::Vector3d> centres;
  for (const auto& [id, im] : model.images) centres[im.name] = im.ProjectionCenter();
  const auto gt = GroundTruthCentres(tum);
  const test::SimilarityFit fit = test::FitSimilarity(centres, gt);
  const Eigen::Vector3d true_up = fit.R.transpose() * Eigen::Vector3d::UnitZ();

  const PointCloud cloud = CloudFromModel(model);
  const auto cam_up = CameraUp(model);
  ASSERT_TRUE(cam_up.has_value());
  const Alignment a = EstimateAlignment(cloud, &model, AlignOptions{}, "tum sparse");
  // Camera height above the recovered floor, in metres, against the mocap height (floor ~ z = 0).
  double gt_height = 0;
  for (const auto& [name, c] : centres) gt_height += gt.at(name).z();
  gt_height /= static_cast<double>(centres.size());
  const double height = a.mean_camera_height * fit.scale;
  std::printf("TUM: %zu images, %zu points, fit rms %.3f m; gravity error %.3f deg (cameras alone %.3f), "
              "camera height %.3f m vs %.3f m (%.2f %%), floor_found %d, confidence %.2f\n",
              model.images.size(), cloud.size(), fit.rms, test::AngleDeg(a.up_input, true_up),
              test::AngleDeg(*cam_up, true_up), height, gt_height, 100 * std::abs(height - gt_height) / gt_height,
              a.floor_found, a.confidence);
  // Measured 1.6 degrees (cameras alone 1.9): the 17-frame sparse model holds ~1900 points, few on
  // planes (docs/align_segment.md).
  EXPECT_LT(test::AngleDeg(a.up_input, true_up), 2.5);
  EXPECT_EQ(a.up_source, "cameras+planes");

  // With the frames themselves, up is their vertical edges' vanishing direction: the issue's
  // 0.5 degree target against the motion capture.
  AlignOptions with_images;
  with_images.images = tum / "rgb";
  const Alignment b = EstimateAlignment(cloud, &model, with_images, "tum sparse");
  std::printf("TUM with the images' vertical edges: gravity error %.3f deg (%zu edges in %zu images, sigma %.3f deg, "
              "%.2f deg from the planes' up)\n",
              test::AngleDeg(b.up_input, true_up), b.vertical_lines, b.vertical_line_images, b.vertical_lines_sigma_deg,
              b.line_plane_angle_deg);
  EXPECT_EQ(b.up_source, "cameras+lines");
  EXPECT_LT(test::AngleDeg(b.up_input, true_up), 0.5);
  EXPECT_GE(b.vertical_lines, 200u);
  EXPECT_EQ(b.vertical_line_images, 17u);
  // The sparse model barely sees the floor: the lowest horizontal support is then a desk, and
  // that must be flagged, with a low confidence, rather than passed off as the floor.
  if (a.floor_found) {
    EXPECT_LT(std::abs(height - gt_height) / gt_height, 0.05);
  } else {
    EXPECT_LT(a.confidence, 0.5);
    EXPECT_FALSE(a.warnings.empty());
  }
}
