// The dense stage: COLMAP depth/normal map files, exact synthetic depths fused by the real
// `colmap stereo_fusion`, our PatchMatch on a reconstructed generated room scored against the
// room's truth, resume, and the failures.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "metricsfm/dense.hpp"
#include "metricsfm/pipeline/dense_stage.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "metricsfm/pipeline/sparse_stage.hpp"
#include "metricsfm/synth.hpp"
#include "support/dense_score.hpp"
#include "support/test_util.hpp"
#include "support/truth_model.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

DenseMap Ramp(int w, int h, int c) {
  DenseMap m(w, h, c);
  for (int k = 0; k < c; ++k)
    for (int r = 0; r < h; ++r)
      for (int col = 0; col < w; ++col) m.at(r, col, k) = float(k * 1000 + r * 10 + col) + 0.25f;
  return m;
}

// The truth of a generated scene as a COLMAP model, with exact points on a grid of pixels of
// every image, tracked through the images that see them (stereo_fusion picks the images it
// checks a pixel against from the points the model's images share).
Reconstruction TruthModelWithPoints(const SynthScene& scene) {
  Reconstruction model = test::TruthModel(scene, ".jpg");  // as WriteSynthDataset names the files (JPEG quality > 0)
  const Camera& cam = model.cameras.at(1);
  const SceneRays rays(scene);
  std::uint64_t next_id = 1;
  for (const auto& pose : scene.poses) {
    for (int gy = 1; gy < 8; ++gy)
      for (int gx = 1; gx < 10; ++gx) {
        const Eigen::Vector2d px(cam.width * gx / 10.0, cam.height * gy / 8.0);
        SceneRayHit hit;
        if (!rays.Cast(pose.center, pose.R_cam_to_world * cam.Unproject(px), hit)) continue;
        const Eigen::Vector3d X = pose.center + hit.t * (pose.R_cam_to_world * cam.Unproject(px));
        Point3D pt;
        pt.point3D_id = next_id;
        pt.xyz = X;
        for (auto& [id, im] : model.images) {
          const Eigen::Vector3d Xc = im.RotationWorldToCamera() * X + im.tvec;
          const auto p = cam.Project(Xc);
          if (!p || p->x() < 0 || p->y() < 0 || p->x() >= double(cam.width) || p->y() >= double(cam.height)) continue;
          SceneRayHit h2;
          const Eigen::Vector3d C = im.ProjectionCenter();
          if (!rays.Cast(C, X - C, h2) || std::abs(h2.t - 1.0) > 1e-3) continue;  // occluded
          pt.track.push_back({id, std::uint32_t(im.points2D.size())});
          im.points2D.push_back({*p, next_id});
        }
        if (pt.track.size() < 2) {  // drop it again
          for (const auto& te : pt.track) model.images[te.image_id].points2D.pop_back();
          continue;
        }
        model.points3D[next_id++] = pt;
      }
  }
  return model;
}

}  // namespace

TEST(DenseMapFile, RoundTripInColmapLayout) {
  test::TempDir dir;
  const DenseMap normals = Ramp(5, 3, 3);
  WriteColmapMat(normals, dir / "n.bin");
  const std::string bytes = ReadFileToString(dir / "n.bin");
  ASSERT_EQ(bytes.substr(0, 6), "5&3&3&");
  ASSERT_EQ(bytes.size(), 6 + 5 * 3 * 3 * sizeof(float));
  // Planar: channel 1, row 2, col 4 sits at index 1*15 + 2*5 + 4.
  float v = 0;
  std::memcpy(&v, bytes.data() + 6 + (15 + 10 + 4) * sizeof(float), sizeof(float));
  EXPECT_EQ(v, 1000 + 20 + 4 + 0.25f);
  EXPECT_EQ(ReadColmapMat(dir / "n.bin"), normals);

  const DenseMap depth = Ramp(640, 480, 1);
  WriteColmapMat(depth, dir / "d.bin");
  EXPECT_EQ(ReadColmapMat(dir / "d.bin"), depth);
}

TEST(DenseMapFile, MalformedFilesAreNamed) {
  test::TempDir dir;
  WriteColmapMat(Ramp(4, 4, 1), dir / "d.bin");
  std::string bytes = ReadFileToString(dir / "d.bin");
  std::ofstream(dir / "short.bin", std::ios::binary) << bytes.substr(0, bytes.size() - 3);
  std::ofstream(dir / "text.bin", std::ios::binary) << "hello world";
  std::ofstream(dir / "zero.bin", std::ios::binary) << "0&4&1&";
  EXPECT_NE(test::ErrorMessage([&] { ReadColmapMat(dir / "short.bin"); }).find("short.bin"), std::string::npos);
  EXPECT_NE(test::ErrorMessage([&] { ReadColmapMat(dir / "short.bin"); }).find("bytes follow"), std::string::npos);
  EXPECT_NE(test::ErrorMessage([&] { ReadColmapMat(dir / "text.bin"); }).find("not a COLMAP"), std::string::npos);
  EXPECT_NE(test::ErrorMessage([&] { ReadColmapMat(dir / "zero.bin"); }).find("implausible"), std::string::npos);
  test::ErrorMessage([&] { ReadColmapMat(dir / "missing.bin"); });
}

// Exact depths and normals ray-cast from the truth poses, written as geometric maps at half the
// image size: COLMAP's own fusion must put every point on the true surface (this pins the file
// layout, the map-to-image scaling and the pixel convention our stereo uses).
TEST(DenseFusion, ExactSyntheticDepthsFuseOntoTheSurface) {
  METRICSFM_REQUIRE_COLMAP();
  Progress::SetEnabled(false);
  test::TempDir dir;
  SynthConfig cfg = SynthPreset("demo");
  cfg.seed = 5;
  cfg.num_images = 8;
  cfg.width = 320;
  cfg.height = 240;
  cfg.supersample = 1;
  WriteSynthDataset(cfg, dir / "scene");
  const SynthScene scene = GenerateScene(cfg);
  WriteModel(TruthModelWithPoints(scene), dir / "truth_model", ModelFormat::kBinary);
  const ColmapRunner colmap(dir / "log");
  const DenseLayout layout{dir / "dense"};
  colmap.Run("image_undistorter", "image_undistorter",
             {"--image_path", (dir / "scene" / "images").string(), "--input_path", (dir / "truth_model").string(),
              "--output_path", layout.root.string(), "--output_type", "COLMAP"});

  const Reconstruction und = ReadModel(layout.sparse());
  const SceneRays rays(scene);
  for (const auto& [id, im] : und.images) {
    const Camera& cam = und.cameras.at(im.camera_id);
    const int w = int(cam.width) / 2, h = int(cam.height) / 2;
    const double sx = double(w) / double(cam.width), sy = double(h) / double(cam.height);
    const Eigen::Matrix3d R = im.RotationWorldToCamera();
    const Eigen::Vector3d C = im.ProjectionCenter();
    DenseMap depth(w, h, 1), normal(w, h, 3);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        // Map pixel (c, r) is image point (c / sx, r / sy), as stereo_fusion scales K.
        const Eigen::Vector3d ray = cam.Unproject({c / sx, r / sy});  // z = 1: t is the depth
        SceneRayHit hit;
        if (!rays.Cast(C, R.transpose() * ray, hit)) continue;
        depth.at(r, c) = float(hit.t);
        Eigen::Vector3d n = R * hit.normal;
        if (n.dot(ray) > 0) n = -n;
        for (int k = 0; k < 3; ++k) normal.at(r, c, k) = float(n(k));
      }
    fs::create_directories(layout.depth_maps());
    fs::create_directories(layout.normal_maps());
    WriteColmapMat(depth, layout.depth_map(im.name, "geometric"));
    WriteColmapMat(normal, layout.normal_map(im.name, "geometric"));
  }
  colmap.Run("stereo_fusion", "stereo_fusion",
             {"--workspace_path", layout.root.string(), "--workspace_format", "COLMAP", "--input_type", "geometric",
              "--output_path", layout.fused().string(), "--StereoFusion.min_num_pixels", "3"});
  const PointCloud fused = ReadPly(layout.fused());
  ASSERT_GT(fused.size(), 5000u);
  EXPECT_TRUE(fused.has_normals());
  EXPECT_TRUE(fused.has_colors());
  const test::DenseScore score =
      test::ScoreDense(fused, und, dir / "scene" / "truth.json", ReadPly(dir / "scene" / "scan.ply"), scene);
  std::printf("exact depths fused: %s\n", score.Text().c_str());
  EXPECT_LT(score.fit_rms_m, 1e-6);
  EXPECT_GT(score.within_2cm, 0.99) << score.Text();
  EXPECT_LT(score.median_error_m, 0.005) << score.Text();
  // Exact depths sit on every surface; the same cloud 1 cm further along x stands 1 cm in front of
  // the wall facing +x, 1 cm behind the one facing -x, and on the others (the scorer's offsets).
  EXPECT_LT(std::abs(score.floor_offset_m), 1e-3) << score.Text();
  for (double o : score.wall_offset_m) EXPECT_LT(std::abs(o), 1e-3) << score.Text();
  ASSERT_NEAR(score.fit_scale, 1.0, 1e-6);  // the model is in the truth's frame: a shift there is a shift in metres
  PointCloud moved = fused;
  for (auto& p : moved.positions) p.x() += 0.01f;
  const test::DenseScore shifted =
      test::ScoreDense(moved, und, dir / "scene" / "truth.json", ReadPly(dir / "scene" / "scan.ply"), scene);
  EXPECT_NEAR(shifted.wall_offset_m[0], 0.01, 2e-3) << shifted.Text();
  EXPECT_NEAR(shifted.wall_offset_m[1], -0.01, 2e-3) << shifted.Text();
  EXPECT_LT(std::abs(shifted.wall_offset_m[2]), 2e-3) << shifted.Text();
  EXPECT_LT(std::abs(shifted.wall_offset_m[3]), 2e-3) << shifted.Text();
  EXPECT_LT(std::abs(shifted.floor_offset_m), 2e-3) << shifted.Text();
}

// The whole stage on a reconstructed generated room: our PatchMatch, fused by COLMAP, scored
// against the truth; then resume, force, and a failed rerun that leaves the result in place.
TEST(Dense, CpuStereoOnAReconstructedRoomMeetsTheAccuracyTargets) {
  METRICSFM_REQUIRE_COLMAP();
  Progress::SetEnabled(false);
  test::TempDir dir;
  SynthConfig cfg = SynthPreset("demo");  // 30 images of 640 x 480
  cfg.seed = 7;
  WriteSynthDataset(cfg, dir / "scene");
  SparseOptions ro;
  ro.images = dir / "scene" / "images";
  ro.features.max_features = 3000;
  Workspace ws(dir / "ws");
  ASSERT_GE(RunSparse(ro, ws).registered, 25u);

  DenseOptions opt;
  opt.backend = DenseBackend::kCpu;
  const DenseSummary s = RunDense(opt, ws);
  EXPECT_EQ(s.backend, "cpu");
  EXPECT_FALSE(s.skipped);
  EXPECT_GE(s.images, 25u);
  const DenseLayout layout{ws.dense()};
  const PointCloud fused = ReadPly(layout.fused());
  EXPECT_EQ(fused.size(), s.fused_points);
  EXPECT_TRUE(fused.has_normals() && fused.has_colors());
  EXPECT_FALSE(fs::exists(ws.root() / "dense.tmp"));
  const Reconstruction und = ReadModel(layout.sparse());
  for (const auto& [id, im] : und.images) {
    const DenseMap d = ReadColmapMat(layout.depth_map(im.name, "geometric"));
    EXPECT_EQ(d.channels, 1);
    EXPECT_EQ(ReadColmapMat(layout.normal_map(im.name, "geometric")).channels, 3);
  }
  const test::DenseScore score = test::ScoreDense(fused, ReadModel(ws.sparse_model()), dir / "scene" / "truth.json",
                                                  ReadPly(dir / "scene" / "scan.ply"), GenerateScene(cfg));
  std::printf("dense test room: %s\n", score.Text().c_str());
  EXPECT_GE(score.within_2cm, 0.85) << score.Text();
  EXPECT_GE(score.within_5cm, 0.95) << score.Text();
  // The 70 %: the plaster walls, a third of what the cameras see, come from the scene
  // planes (without them: 60 %, walls 15 %).
  EXPECT_GE(score.completeness_5cm, 0.70) << score.Text();
  EXPECT_GE(score.completeness_walls, 0.60) << score.Text();
  EXPECT_GE(s.mvs.scene_planes, 4u);
  EXPECT_GT(s.mvs.plane_filled, 0u);
  {
    std::ifstream report(ws.report());
    const auto j = nlohmann::json::parse(report);
    ASSERT_TRUE(j["stages"].contains("dense"));
    EXPECT_EQ(j["stages"]["dense"]["fused_points"].get<double>(), double(s.fused_points));
    EXPECT_EQ(j["stages"]["dense"]["images"].get<double>(), double(s.images));
    EXPECT_EQ(j["stages"]["dense"]["plane_filled_pixels"].get<double>(), double(s.mvs.plane_filled));
  }

  // Same inputs: skipped, untouched.
  const auto before = fs::last_write_time(layout.fused());
  const DenseSummary again = RunDense(opt, ws);
  EXPECT_TRUE(again.skipped);
  EXPECT_EQ(again.fused_points, s.fused_points);
  EXPECT_EQ(fs::last_write_time(layout.fused()), before);

  // Options that leave no depth at all: fusion yields nothing, a clear error, the earlier
  // result stays.
  DenseOptions none = opt;
  none.mvs.min_texture = 1.0;  // no window of grey levels in 0..1 varies that much
  none.max_images = 10;        // and the model cut to 10 images on the way
  const std::string msg = test::ErrorMessage([&] { RunDense(none, ws); }, ErrorKind::kReconstructionFailed);
  EXPECT_NE(msg.find("no points"), std::string::npos) << msg;
  EXPECT_EQ(ReadPly(layout.fused()).size(), s.fused_points);
  EXPECT_FALSE(fs::exists(ws.root() / "dense.tmp"));
  EXPECT_FALSE(fs::exists(ws.dense_views_tmp()));

  // At most 10 of the images: depth maps of those only, the sparse model untouched.
  DenseOptions few = opt;
  few.max_images = 10;
  const DenseSummary f = RunDense(few, ws);
  EXPECT_FALSE(f.skipped);
  EXPECT_EQ(f.images, 10u);
  EXPECT_EQ(f.model_images, s.images);
  EXPECT_EQ(ReadModel(layout.sparse()).images.size(), 10u);
  EXPECT_EQ(ReadModel(ws.sparse_model()).images.size(), s.images);
  EXPECT_GT(f.fused_points, 0u);
  EXPECT_LT(f.fused_points, s.fused_points);
  EXPECT_FALSE(fs::exists(ws.dense_views_tmp()));
  const auto dense = nlohmann::json::parse(ReadFileToString(ws.report()))["stages"]["dense"];
  EXPECT_EQ(dense["images"].get<double>(), 10.0);
  EXPECT_EQ(dense["model_images"].get<double>(), double(s.images));
}

TEST(Dense, ErrorsWithoutASparseModelOrCuda) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir dir;
  Workspace ws(dir / "ws");
  DenseOptions opt;
  const std::string msg = test::ErrorMessage([&] { RunDense(opt, ws); });
  EXPECT_NE(msg.find("no sparse model"), std::string::npos) << msg;

  // A (tiny) model so that the backend check is reached.
  Reconstruction model;
  model.cameras[1] = MakeCamera(CameraModelId::kPinhole, 64, 48, 50);
  model.cameras[1].camera_id = 1;
  WriteModel(model, ws.sparse_model(), ModelFormat::kBinary);
  fs::create_directories(dir / "images");
  opt.images = dir / "images";
  opt.backend = DenseBackend::kColmap;
  if (ColmapRunner(ws.log_dir()).info().has_cuda) GTEST_SKIP() << "colmap has CUDA: the no-CUDA error cannot occur";
  const std::string cuda = test::ErrorMessage([&] { RunDense(opt, ws); }, ErrorKind::kExternalTool);
  EXPECT_NE(cuda.find("without CUDA"), std::string::npos) << cuda;
  opt.images = dir / "nowhere";
  EXPECT_NE(test::ErrorMessage([&] { RunDense(opt, ws); }).find("nowhere"), std::string::npos);
}
