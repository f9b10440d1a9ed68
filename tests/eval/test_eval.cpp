// Evaluation: readers, pose matching, distances against brute force, and Evaluate on a
// synthetic room (against truth.json) and on the real PCL room scan (moved and scaled by 1.02).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "metricsfm/eval.hpp"
#include "metricsfm/pipeline/evaluate_stage.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/synth.hpp"
#include "support/box_room.hpp"
#include "support/similarity_fit.hpp"
#include "support/test_util.hpp"

namespace fs = std::filesystem;
using namespace metricsfm;
using metricsfm::test::ErrorMessage;
using metricsfm::test::TempDir;

namespace {

void WriteText(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

double RotationAngleDeg(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp((R.trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
}

// A COLMAP model whose cameras sit at `centres` with the world-to-camera rotations `R_w2c`.
void WriteCameras(const fs::path& dir, const std::vector<std::string>& names, const std::vector<Eigen::Vector3d>& centres,
                  const std::vector<Eigen::Matrix3d>& R_w2c) {
  Reconstruction rec;
  rec.cameras[1] = MakeCamera(CameraModelId::kPinhole, 640, 480, 500);
  rec.cameras[1].camera_id = 1;
  for (std::size_t i = 0; i < names.size(); ++i) {
    Image im;
    im.image_id = static_cast<std::uint32_t>(i + 1);
    im.camera_id = 1;
    im.name = names[i];
    im.qvec = RotationToQuaternion(R_w2c[i]);
    im.tvec = -R_w2c[i] * centres[i];
    rec.images[im.image_id] = im;
  }
  WriteModel(rec, dir, ModelFormat::kBinary);
}

PointCloud Apply(const PointCloud& c, double s, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  PointCloud out;
  for (const auto& p : c.positions) out.positions.push_back((s * R * p.cast<double>() + t).cast<float>());
  return out;
}

template <typename T>
void Put(std::string& buf, std::size_t at, T v) {
  if (buf.size() < at + sizeof(T)) buf.resize(at + sizeof(T), '\0');
  std::memcpy(buf.data() + at, &v, sizeof(T));
}

// A minimal LAS file: version 1.minor, point format `format` (0-3), no VLRs.
void WriteLas(const fs::path& p, int minor, int format, const std::vector<Eigen::Vector3d>& pts,
              const std::vector<std::array<std::uint16_t, 3>>& rgb) {
  const std::uint16_t header_size = minor >= 4 ? 375 : 227;
  const std::uint16_t lengths[] = {20, 28, 26, 34};
  const std::uint16_t len = lengths[format];
  std::string h(header_size, '\0');
  std::memcpy(h.data(), "LASF", 4);
  h[24] = 1;
  h[25] = static_cast<char>(minor);
  Put<std::uint16_t>(h, 94, header_size);
  Put<std::uint32_t>(h, 96, header_size);
  Put<std::uint32_t>(h, 100, 0);
  h[104] = static_cast<char>(format);
  Put<std::uint16_t>(h, 105, len);
  Put<std::uint32_t>(h, 107, minor >= 4 ? 0u : static_cast<std::uint32_t>(pts.size()));
  for (int k = 0; k < 3; ++k) {
    Put<double>(h, 131 + 8 * static_cast<std::size_t>(k), 0.001);
    Put<double>(h, 155 + 8 * static_cast<std::size_t>(k), 100.0 * k);
  }
  if (minor >= 4) Put<std::uint64_t>(h, 247, pts.size());
  h.resize(header_size);
  std::string data;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::string r(len, '\0');
    for (int k = 0; k < 3; ++k)
      Put<std::int32_t>(r, 4 * static_cast<std::size_t>(k), static_cast<std::int32_t>(std::lround((pts[i][k] - 100.0 * k) / 0.001)));
    Put<std::uint16_t>(r, 12, static_cast<std::uint16_t>(7 * i));
    if (format >= 2) {
      const std::size_t at = format == 2 ? 20 : 28;
      for (int k = 0; k < 3; ++k) Put<std::uint16_t>(r, at + 2 * static_cast<std::size_t>(k), rgb[i][static_cast<std::size_t>(k)]);
    }
    data += r;
  }
  std::ofstream(p, std::ios::binary) << h << data;
}

class Quiet : public ::testing::Test {
 protected:
  void SetUp() override { Progress::SetEnabled(false); }
};
using EvalReaders = Quiet;
using EvalDistances = Quiet;
using EvalPoses = Quiet;
using EvalSynthetic = Quiet;
using EvalRealScan = Quiet;
using EvalBadInput = Quiet;

}  // namespace

TEST_F(EvalReaders, PtsWithCountLineIntensityAndColour) {
  TempDir tmp;
  WriteText(tmp / "a.pts", "3\n1 2 3 10 255 0 0\n4 5 6 20 0 255 0\n-1 -2 -3.5 30 0 0 255\n");
  const PointCloud c = ReadReferenceCloud(tmp / "a.pts");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_FLOAT_EQ(c.positions[2].z(), -3.5f);
  ASSERT_TRUE(c.has_colors());
  EXPECT_EQ(c.colors[1][1], 255);
  ASSERT_NE(c.FindField("intensity"), nullptr);
  EXPECT_DOUBLE_EQ(c.FindField("intensity")->values[2], 30);
  WriteText(tmp / "b.pts", "2\n1 2\n");
  EXPECT_NE(ErrorMessage([&] { ReadReferenceCloud(tmp / "b.pts"); }).find("line 2"), std::string::npos);
}

TEST_F(EvalReaders, PtxAppliesRegistrationAndDropsNoReturns) {
  TempDir tmp;
  // 2 columns x 2 rows; the matrix is row-vector form: the last row translates by (10, 20, 30).
  WriteText(tmp / "a.ptx",
            "2\n2\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
            "0 -1 0 0\n1 0 0 0\n0 0 1 0\n10 20 30 1\n"
            "1 0 0 0.5\n0 0 0 0\n0 2 0 0.5\n0 0 3 0.5\n");
  const PointCloud c = ReadReferenceCloud(tmp / "a.ptx");
  ASSERT_EQ(c.size(), 3u);  // the (0, 0, 0) point is a missing return
  // (1,0,0) as a row vector times M: (0, -1, 0) + (10, 20, 30).
  EXPECT_NEAR(c.positions[0].x(), 10, 1e-5);
  EXPECT_NEAR(c.positions[0].y(), 19, 1e-5);
  EXPECT_NEAR(c.positions[1].x(), 12, 1e-5);  // (0,2,0) -> (2, 0, 0) + t
  EXPECT_NEAR(c.positions[2].z(), 33, 1e-5);
  WriteText(tmp / "short.ptx", "2\n2\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1 1 1 0.5\n");
  EXPECT_NE(ErrorMessage([&] { ReadReferenceCloud(tmp / "short.ptx"); }).find("scan ends after 1 of 4 points"), std::string::npos);
}

TEST_F(EvalReaders, LasVersionsAndPointFormats) {
  TempDir tmp;
  const std::vector<Eigen::Vector3d> pts{{1.5, 102.25, 203.125}, {-3.001, 100, 199.999}};
  const std::vector<std::array<std::uint16_t, 3>> rgb8{{{255, 0, 10}}, {{0, 128, 0}}}, rgb16{{{65535, 0, 2560}}, {{0, 32768, 0}}};
  for (int minor : {2, 3, 4})
    for (int format : {0, 1, 2, 3}) {
      SCOPED_TRACE("LAS 1." + std::to_string(minor) + " format " + std::to_string(format));
      const fs::path p = tmp / ("f" + std::to_string(minor) + std::to_string(format) + ".las");
      WriteLas(p, minor, format, pts, format == 3 ? rgb16 : rgb8);
      const PointCloud c = ReadReferenceCloud(p);
      ASSERT_EQ(c.size(), 2u);
      for (std::size_t i = 0; i < 2; ++i)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(c.positions[i][k], pts[i][k], 1e-4);
      EXPECT_DOUBLE_EQ(c.FindField("intensity")->values[1], 7);
      if (format >= 2) {
        ASSERT_TRUE(c.has_colors());
        EXPECT_EQ(c.colors[0][0], 255);
        EXPECT_EQ(c.colors[0][2], 10);
        EXPECT_EQ(c.colors[1][1], 128);
      } else {
        EXPECT_FALSE(c.has_colors());
      }
    }
  // Truncated point data and a compressed file are refused with their reason.
  WriteLas(tmp / "t.las", 2, 1, pts, rgb8);
  fs::resize_file(tmp / "t.las", fs::file_size(tmp / "t.las") - 5);
  EXPECT_NE(ErrorMessage([&] { ReadReferenceCloud(tmp / "t.las"); }).find("header promises 2 points"), std::string::npos);
  std::string bytes = ReadFileToString(tmp / "f20.las");
  bytes[104] = static_cast<char>(0x83);
  std::ofstream(tmp / "z.las", std::ios::binary) << bytes;
  EXPECT_NE(ErrorMessage([&] { ReadReferenceCloud(tmp / "z.las"); }).find("LAZ"), std::string::npos);
}

TEST_F(EvalReaders, CommandLineHelpers) {
  TempDir tmp;
  EXPECT_EQ(ParseInitialAlignment("features"), InitialAlignment::kFeatures);
  ErrorMessage([] { ParseInitialAlignment("icp"); }, ErrorKind::kUsage);
  EXPECT_DOUBLE_EQ(ParseUnitScale("mm"), 0.001);
  EXPECT_DOUBLE_EQ(ParseUnitScale("0.5"), 0.5);
  ErrorMessage([] { ParseUnitScale("furlong"); }, ErrorKind::kUsage);
  WriteText(tmp / "t.txt", "0 -1 0 1\n1 0 0 2\n0 0 1 3\n0 0 0 1\n");
  const Eigen::Matrix4d T = ReadRigidTransform(tmp / "t.txt");
  EXPECT_DOUBLE_EQ(T(0, 1), -1);
  EXPECT_DOUBLE_EQ(T(2, 3), 3);
  WriteText(tmp / "t.json", R"({"scale": 2, "matrix": [[2,0,0,0],[0,2,0,0],[0,0,2,0],[0,0,0,1]]})");
  EXPECT_NE(ErrorMessage([&] { ReadRigidTransform(tmp / "t.json"); }).find("never rescales"), std::string::npos);
}

TEST_F(EvalDistances, KdTreeEqualsBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-2, 2);
  std::vector<Eigen::Vector3f> a(3000), b(5000);
  for (auto& p : a) p = {u(rng), u(rng), u(rng)};
  for (auto& p : b) p = {u(rng), u(rng), 0.3f * u(rng)};
  for (int threads : {1, 2}) {
    const auto d = NearestDistances(a, b, threads);
    ASSERT_EQ(d.size(), a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      float best = std::numeric_limits<float>::infinity();
      for (const auto& q : b) best = std::min(best, (a[i] - q).squaredNorm());
      ASSERT_NEAR(d[i], std::sqrt(best), 1e-6f) << "query " << i;
    }
  }
  const DistanceStats s = Summarize({1, 2, 3, 4, 10});
  EXPECT_DOUBLE_EQ(s.mean, 4);
  EXPECT_DOUBLE_EQ(s.median, 3);
  EXPECT_DOUBLE_EQ(s.max, 10);
  EXPECT_NEAR(s.rms, std::sqrt(130.0 / 5), 1e-12);
}

TEST_F(EvalPoses, TumTimestampsInterpolateAndStrechaCameras) {
  TempDir tmp;
  // The camera turns 90 degrees about z between 10.0 and 10.5.
  WriteText(tmp / "gt.txt",
            "# time x y z qx qy qz qw\n10.0 0 0 0 0 0 0 1\n10.5 1 2 0 0 0 0.70710678 0.70710678\n11.0 2 2 2 0 0 0.70710678 0.70710678\n");
  const auto poses = ReadReferencePoses(tmp / "gt.txt");
  ASSERT_EQ(poses.size(), 3u);
  const auto m = MatchPoses({{"10.25.png", {0, 0, 0}}, {"rgb/10.900000.png", {0, 0, 0}}, {"9.5.png", {0, 0, 0}}, {"9.95.png", {0, 0, 0}},
                             {"other.png", {0, 0, 0}}},
                            poses, 0.3);
  ASSERT_EQ(m.size(), 3u);  // 9.5 is too far before the trajectory, other.png has no time
  EXPECT_NEAR((m[0].reference - Eigen::Vector3d(0.5, 1, 0)).norm(), 0, 1e-9);
  // Orientations interpolate too (slerp): half way, 45 degrees.
  EXPECT_LT((m[0].reference_R_cam_to_world - Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix()).norm(), 1e-6);
  EXPECT_NEAR((m[1].reference - Eigen::Vector3d(1.8, 2, 1.6)).norm(), 0, 1e-9);
  EXPECT_NEAR(m[2].reference.norm(), 0, 1e-9);

  // Named frames with times (a generated video's truth.json): a keyframe named by its time finds
  // its frame; a name still wins over a time.
  std::vector<ReferencePose> frames(3);
  for (int i = 0; i < 3; ++i) {
    frames[static_cast<std::size_t>(i)].name = "frame_000" + std::to_string(i) + ".jpg";
    frames[static_cast<std::size_t>(i)].timestamp = i / 30.0;
    frames[static_cast<std::size_t>(i)].center = Eigen::Vector3d(i, 0, 0);
  }
  const auto k = MatchPoses({{"000000.033.jpg", {0, 0, 0}}, {"frame_0002.jpg", {0, 0, 0}}}, frames, 0.02);
  ASSERT_EQ(k.size(), 2u);
  EXPECT_NEAR(k[0].reference.x(), 0.99, 1e-9) << "33 ms: interpolated just before frame 1";
  EXPECT_EQ(k[1].reference.x(), 2.0);

  METRICSFM_REQUIRE_SHARED_DATA(strecha, "strecha_fountain_p11");
  const auto cams = ReadReferencePoses(strecha / "gt_dense_cameras");
  ASSERT_EQ(cams.size(), 11u);
  EXPECT_EQ(cams[0].name, "0000.jpg");
  EXPECT_NEAR((cams[0].center - Eigen::Vector3d(-7.28137, -7.57667, 0.204446)).norm(), 0, 1e-9);
  EXPECT_NEAR((cams[0].R_cam_to_world.transpose() * cams[0].R_cam_to_world - Eigen::Matrix3d::Identity()).norm(), 0, 1e-4);
}

TEST_F(EvalPoses, OrientationFitRecoversTheRotationAndItsSpread) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.5 * M_PI / 180);  // 0.5 degrees per axis
  const Eigen::Matrix3d truth = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  std::vector<Eigen::Matrix3d> model, reference;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d c2w = Eigen::AngleAxisd(0.03 * i, Eigen::Vector3d(std::sin(i), 1, std::cos(i)).normalized()).toRotationMatrix();
    const Eigen::Vector3d e(noise(rng), noise(rng), noise(rng));
    model.push_back(c2w.transpose());
    reference.push_back(Eigen::AngleAxisd(e.norm(), e.normalized()).toRotationMatrix() * truth * c2w);
  }
  const OrientationFit fit = FitOrientations(model, reference);
  EXPECT_LT(RotationAngleDeg(fit.model_to_reference.transpose() * truth), 0.1);
  // Three axes of 0.5 degrees each: an rms angle of 0.5 * sqrt(3) = 0.87 degrees.
  EXPECT_NEAR(fit.rms_deg, 0.87, 0.1);
  EXPECT_THROW(FitOrientations({}, {}), Error);
}

TEST_F(EvalPoses, TumFramesMatchTheirTrajectory) {
  METRICSFM_REQUIRE_SHARED_DATA(tum, "tum_fr3_long_office");
  const auto poses = ReadReferencePoses(tum / "groundtruth.txt");
  std::vector<std::pair<std::string, Eigen::Vector3d>> frames;
  for (const auto& e : fs::directory_iterator(tum / "rgb")) frames.emplace_back(e.path().filename().string(), Eigen::Vector3d::Zero());
  ASSERT_EQ(frames.size(), 17u);
  const auto m = MatchPoses(frames, poses, 0.1);
  EXPECT_EQ(m.size(), frames.size());  // the first frame lies 67 ms before the first pose
  for (const auto& x : m) EXPECT_LT(x.reference.norm(), 10) << x.name;
}

// A synthetic room: the metric model is the truth moved, rotated and made 3 % too large, with
// centimetre noise on the cameras. Evaluate's scale error must equal the one computed here,
// independently, from truth.json's camera centres.
TEST_F(EvalSynthetic, ScaleErrorMatchesTruthCameras) {
  TempDir tmp;
  SynthConfig cfg = SynthPreset("demo");
  cfg.seed = 5;
  cfg.num_images = 12;
  cfg.width = 160;
  cfg.height = 120;
  cfg.supersample = 1;
  cfg.scan_spacing = 0.04;
  cfg.threads = 2;
  WriteSynthDataset(cfg, tmp / "room");
  const nlohmann::json truth = nlohmann::json::parse(ReadFileToString(tmp / "room" / "truth.json"));
  const PointCloud scan = ReadPly(tmp / "room" / "scan.ply");

  const double s = 1.03;
  const Eigen::Matrix3d Rm = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.1, -0.2, 1).normalized()).toRotationMatrix();
  const Eigen::Vector3d tm(0.7, -1.2, 0.05);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<std::string> names;
  std::vector<Eigen::Vector3d> centres;
  std::vector<Eigen::Matrix3d> rots;
  std::map<std::string, Eigen::Vector3d> model_c, truth_c;
  for (const auto& im : truth["images"]) {
    Eigen::Vector3d c;
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r) {
      c[r] = im["camera_to_world"]["translation"][static_cast<std::size_t>(r)].get<double>();
      for (int k = 0; k < 3; ++k) R(r, k) = im["camera_to_world"]["rotation"][static_cast<std::size_t>(r)][static_cast<std::size_t>(k)].get<double>();
    }
    const Eigen::Vector3d cm = s * Rm * c + tm + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    names.push_back(im["name"].get<std::string>());
    centres.push_back(cm);
    rots.push_back(R.transpose() * Rm.transpose());
    model_c[names.back()] = cm;
    truth_c[names.back()] = c;
  }
  WriteCameras(tmp / "model", names, centres, rots);
  WritePly(Apply(scan, s, Rm, tm), tmp / "model.ply");
  const auto fit = test::FitSimilarity(model_c, truth_c);
  const double expected = (1 / fit.scale - 1) * 100;
  ASSERT_NEAR(expected, 3.0, 0.3);  // the noise moves it a little away from the construction

  EvalOptions o;
  o.model_dir = tmp / "model";
  o.cloud = tmp / "model.ply";
  o.reference = tmp / "room" / "scan.ply";
  o.reference_poses = tmp / "room" / "truth.json";
  o.out = tmp / "eval";
  o.threads = 2;
  const EvalResult r = Evaluate(o);
  EXPECT_EQ(r.alignment, "poses");
  EXPECT_EQ(r.scale_error_source, "poses");
  EXPECT_EQ(r.matched_poses, names.size());
  EXPECT_NEAR(r.scale_error_pct, expected, 0.1);
  EXPECT_NEAR(r.cloud_scale_error_pct, 3.0, 0.2);
  std::printf("[figures] synthetic: evaluate %.4f %%, independent from truth.json %.4f %%, clouds %.4f %%, constructed 3 %%\n",
              r.scale_error_pct, expected, r.cloud_scale_error_pct);  // the clouds alone say the same
  // The model was rotated by Rm, so its z is not up: the gravity error is Rm's tilt.
  const double tilt = std::acos((Rm.transpose() * Eigen::Vector3d::UnitZ()).z()) * 180 / M_PI;
  EXPECT_NEAR(r.gravity_error_deg, tilt, 0.2);
  // The cameras' orientations are exact here (only the centres are noisy): the same tilt to
  // rounding, and no spread.
  EXPECT_NEAR(r.gravity_error_orientations_deg, tilt, 1e-6);
  EXPECT_LT(r.orientation_rms_deg, 1e-6);
  // Scored without rescaling: a 3 % larger model is visibly off at the walls.
  EXPECT_GT(r.dist_model_to_reference.p95, 0.02);
  ASSERT_EQ(r.scores.size(), 6u);
  EXPECT_LE(r.scores[0].f1, r.scores[5].f1);
  EXPECT_GT(r.scores[5].f1, 0.9);
  const nlohmann::json j = nlohmann::json::parse(ReadFileToString(tmp / "eval" / "eval.json"));
  for (const char* key : {"scale_error_pct", "gravity_error_deg", "gravity_error_orientations_deg", "orientation_rms_deg",
                          "distances", "scores", "floor_offset_m", "heights"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["scale_error_pct"].get<double>(), r.scale_error_pct, 1e-9);
  const PointCloud d = ReadPly(tmp / "eval" / "distances.ply");
  ASSERT_NE(d.FindField("distance"), nullptr);
  EXPECT_EQ(d.size(), scan.size());
  EXPECT_TRUE(fs::exists(tmp / "eval" / "report.html"));
}

namespace {

struct MovedRoom {
  double s = 1.02;
  Eigen::Matrix3d R = Eigen::AngleAxisd(35 * M_PI / 180, Eigen::Vector3d(0.2, 0.3, 1).normalized()).toRotationMatrix();
  Eigen::Vector3d t{1.5, -2.0, 0.3};
};

void ExpectRecoveredMotion(const EvalResult& r, const MovedRoom& m) {
  EXPECT_NEAR(r.scale_error_pct, 2.0, 0.1);
  EXPECT_NEAR(r.cloud_scale_error_pct, 2.0, 0.1);
  // model -> reference is the inverse similarity: x = R^T (y - t) / s.
  const Eigen::Matrix4d S = r.cloud_similarity_model_to_reference;
  const double scale = S.block<3, 3>(0, 0).col(0).norm();
  EXPECT_NEAR(scale, 1 / m.s, 0.001);
  EXPECT_LT(RotationAngleDeg(S.block<3, 3>(0, 0) / scale * m.R), 0.1);
  EXPECT_LT((S.block<3, 1>(0, 3) - (-m.R.transpose() * m.t / m.s)).norm(), 0.02);
  // The scored rigid motion: close, though a rigid fit of a 2 % larger room tilts a little.
  EXPECT_LT(RotationAngleDeg(r.model_to_reference.block<3, 3>(0, 0) * m.R), 0.5);
  const double tilt = std::acos((m.R.transpose() * Eigen::Vector3d::UnitZ()).z()) * 180 / M_PI;
  EXPECT_NEAR(r.gravity_error_deg, tilt, 0.2);
}

}  // namespace

TEST_F(EvalRealScan, PclRoomMovedAndScaledWithPoses) {
  METRICSFM_REQUIRE_SHARED_DATA(data, "pcl_room_scan");
  TempDir tmp;
  const PointCloud scan = ReadReferenceCloud(data / "room_scan1.pcd");
  const MovedRoom m;
  WritePly(Apply(scan, m.s, m.R, m.t), tmp / "model.ply");
  // Cameras on a loop inside the room, as a capture would be; the model's are moved with the
  // model and carry 5 mm of noise.
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0, 0.005);
  std::vector<std::string> names;
  std::vector<Eigen::Vector3d> ref_c, model_c;
  std::vector<Eigen::Matrix3d> ref_r, model_r;
  for (int i = 0; i < 16; ++i) {
    const double a = 2 * M_PI * i / 16;
    names.push_back("img_" + std::to_string(i) + ".jpg");
    ref_c.emplace_back(1.5 * std::cos(a), 1.2 * std::sin(a), 0.2 + 0.1 * std::sin(3 * a));
    ref_r.push_back(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix());
    model_c.push_back(m.s * m.R * ref_c.back() + m.t + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    model_r.push_back(ref_r.back() * m.R.transpose());
  }
  WriteCameras(tmp / "ref_poses", names, ref_c, ref_r);
  WriteCameras(tmp / "model", names, model_c, model_r);
  EvalOptions o;
  o.model_dir = tmp / "model";
  o.cloud = tmp / "model.ply";
  o.reference = data / "room_scan1.pcd";
  o.reference_poses = tmp / "ref_poses";
  o.out = tmp / "eval";
  o.threads = 2;
  const EvalResult r = Evaluate(o);
  EXPECT_EQ(r.alignment, "poses");
  EXPECT_NEAR(r.pose_scale_error_pct, 2.0, 0.1);
  ExpectRecoveredMotion(r, m);
  // The camera-centre similarity recovers the motion too, to its 5 mm noise.
  const Eigen::Matrix4d P = r.similarity_model_to_reference;
  EXPECT_LT(RotationAngleDeg(P.block<3, 3>(0, 0) / P.block<3, 3>(0, 0).col(0).norm() * m.R), 0.3);
  std::printf("[figures] pcl_room poses: scale error %.3f %% (cloud %.3f %%), gravity %.3f deg, median %.4f m\n", r.scale_error_pct,
              r.cloud_scale_error_pct, r.gravity_error_deg, r.dist_model_to_reference.median);
}

TEST_F(EvalRealScan, PclRoomMovedAndScaledAutomaticAlignment) {
  METRICSFM_REQUIRE_SHARED_DATA(data, "pcl_room_scan");
  TempDir tmp;
  const PointCloud scan = ReadReferenceCloud(data / "room_scan1.pcd");
  const MovedRoom m;
  WritePly(Apply(scan, m.s, m.R, m.t), tmp / "model.ply");
  EvalOptions o;
  o.cloud = tmp / "model.ply";
  o.reference = data / "room_scan1.pcd";
  o.out = tmp / "eval";
  o.threads = 2;
  const EvalResult r = Evaluate(o);
  EXPECT_EQ(r.alignment, "features");
  EXPECT_EQ(r.scale_error_source, "cloud");
  ExpectRecoveredMotion(r, m);
  // The scored (rigid) distances keep the 2 % error: walls metres away are centimetres off.
  EXPECT_GT(r.dist_model_to_reference.p95, 0.01);
  for (const auto& [k, v] : r.step_seconds) std::printf("[figures] step %s %.2f s\n", k.c_str(), v);
  std::printf("[figures] pcl_room automatic: scale error %.3f %%, gravity %.3f deg, median %.4f m, p95 %.4f m, %.1f s\n",
              r.scale_error_pct, r.gravity_error_deg, r.dist_model_to_reference.median, r.dist_model_to_reference.p95, r.seconds);
}

TEST_F(EvalBadInput, MillimetresNoOverlapEmpty) {
  TempDir tmp;
  // A small room-like cloud: floor and two walls.
  PointCloud room;
  for (int i = 0; i < 60; ++i)
    for (int k = 0; k < 60; ++k) {
      room.positions.emplace_back(0.07f * i, 0.06f * k, 0.0f);
      room.positions.emplace_back(0.07f * i, 0.0f, 0.045f * k);
      room.positions.emplace_back(0.0f, 0.06f * i, 0.045f * k);
    }
  WritePly(room, tmp / "model.ply");
  WritePly(Apply(room, 1000, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()), tmp / "mm.ply");
  WritePly(Apply(room, 1, Eigen::Matrix3d::Identity(), Eigen::Vector3d(200, 0, 0)), tmp / "far.ply");
  WriteText(tmp / "empty.ply", "");
  WriteText(tmp / "novertex.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  EvalOptions o;
  o.cloud = tmp / "model.ply";
  o.out = tmp / "eval";
  o.threads = 2;
  o.reference = tmp / "mm.ply";
  std::string msg = ErrorMessage([&] { Evaluate(o); });
  EXPECT_NE(msg.find("mm.ply"), std::string::npos) << msg;
  EXPECT_NE(msg.find("millimetres"), std::string::npos) << msg;
  // Giving the unit makes it usable.
  o.reference_unit_scale = 0.001;
  o.initial = InitialAlignment::kIdentity;
  const EvalResult ok = Evaluate(o);
  EXPECT_LT(ok.dist_model_to_reference.max, 1e-3);
  EXPECT_NEAR(ok.scores[0].f1, 1.0, 1e-9);
  o.reference_unit_scale = 0;

  o.reference = tmp / "far.ply";
  msg = ErrorMessage([&] { Evaluate(o); });
  EXPECT_NE(msg.find("does not overlap"), std::string::npos) << msg;
  o.reference = tmp / "empty.ply";
  msg = ErrorMessage([&] { Evaluate(o); });
  EXPECT_NE(msg.find("empty file"), std::string::npos) << msg;
  o.reference = tmp / "novertex.ply";
  msg = ErrorMessage([&] { Evaluate(o); });
  EXPECT_NE(msg.find("no points"), std::string::npos) << msg;
  o.reference = tmp / "missing.ply";
  msg = ErrorMessage([&] { Evaluate(o); });
  EXPECT_NE(msg.find("missing.ply"), std::string::npos) << msg;
  // A workspace without WS/metric names what is missing; no reference at all is a usage error.
  EvalOptions w;
  Workspace empty_ws(tmp / "ws");
  w.reference = tmp / "model.ply";
  msg = ErrorMessage([&] { RunEvaluate(w, &empty_ws); });
  EXPECT_NE(msg.find("no metric model"), std::string::npos) << msg;
  w.reference.clear();
  ErrorMessage([&] { RunEvaluate(w, &empty_ws); }, ErrorKind::kUsage);
  // The failures left the earlier result in place.
  const nlohmann::json kept = nlohmann::json::parse(ReadFileToString(tmp / "eval" / "eval.json"));
  EXPECT_DOUBLE_EQ(kept["reference"]["unit_scale"].get<double>(), 0.001);
}

// A workspace: WS/metric/fused.ply with a table top at 0.74 m, transform.json evidence naming
// the table's segment, segments.json locating it; the reference is the room moved (floor at
// z = -1.2). The table is found in the reference at its height, the floor offset is ~0, and the
// stage lands in WS/report.json.
TEST_F(EvalSynthetic, WorkspaceHeightsFloorAndStage) {
  TempDir tmp;
  const fs::path ws = tmp / "ws";
  PointCloud room = test::BoxRoomScan(Eigen::Vector3f(5, 4, 2.6f), 0.04f);
  for (float u = 1; u <= 2.2f; u += 0.02f)  // table top, 1.2 x 0.8 m, and a cabinet as an L-shaped asymmetry
    for (float v = 1; v <= 1.8f; v += 0.02f) room.positions.emplace_back(u, v, 0.74f);
  for (float u = 3.5f; u <= 4.9f; u += 0.02f)
    for (float w = 0; w <= 1.1f; w += 0.02f) room.positions.emplace_back(u, 3.4f, w);
  fs::create_directories(ws / "metric");
  WritePly(room, ws / "metric" / "fused.ply");
  const double scale = 0.5;  // metres per aligned unit
  WriteText(ws / "metric" / "transform.json", R"({"scale": 0.5, "scale_sigma": 0.005, "scale_interval95": [0.49, 0.51], "status": "ok",
    "evidence": [{"segment": 4, "class": "table_top", "height_model": 1.48, "height_m": 0.74, "prior_mean_m": 0.74, "prior_sigma_m": 0.015, "weight": 1}]})");
  fs::create_directories(ws / "aligned");
  WriteText(ws / "aligned" / "segments.json", "{\"segments\": [{\"id\": 4, \"class\": \"horizontal\", \"centroid\": [" + std::to_string(1.6 / scale) + ", " +
                                                  std::to_string(1.4 / scale) + ", 1.48], \"height\": 1.48}]}");
  WriteText(ws / "report.json", R"({"stages": {"mapping": {"seconds": 12.5, "registered": 30}}, "warnings": []})");
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t(2, -1, -1.2);
  // The reference has the table 2 cm lower than the model claims.
  PointCloud ref = Apply(room, 1, R, t);
  for (auto& p : ref.positions)
    if (std::abs(p.z() - (0.74 - 1.2)) < 1e-4) p.z() -= 0.02f;
  WritePly(ref, tmp / "ref.ply");
  EvalOptions o;
  Workspace workspace(ws);
  o.reference = tmp / "ref.ply";
  o.initial = InitialAlignment::kTransform;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisd(0.31, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // 0.6 deg and 5 cm off
  T.block<3, 1>(0, 3) = t + Eigen::Vector3d(0.05, 0, 0);
  o.initial_transform = T;
  o.threads = 2;
  const EvalResult r = RunEvaluate(o, &workspace);
  EXPECT_NEAR(r.scale_error_pct, 0, 0.1);
  EXPECT_LT(RotationAngleDeg(r.model_to_reference.block<3, 3>(0, 0) * R.transpose()), 0.05);
  EXPECT_NEAR(r.floor_offset_m, 0, 0.005);
  EXPECT_NEAR(r.gravity_error_deg, 0, 0.05);
  ASSERT_EQ(r.heights.size(), 1u);
  EXPECT_EQ(r.heights[0].cls, "table_top");
  EXPECT_NEAR(r.heights[0].model_m, 0.74, 1e-9);
  EXPECT_NEAR(r.heights[0].reference_m, 0.72, 0.005);
  const nlohmann::json j = nlohmann::json::parse(ReadFileToString(ws / "eval" / "eval.json"));
  EXPECT_DOUBLE_EQ(j["stages"]["mapping"]["seconds"].get<double>(), 12.5);
  EXPECT_NEAR(j["heights"][0]["difference_m"].get<double>(), 0.02, 0.005);
  const nlohmann::json report = nlohmann::json::parse(ReadFileToString(ws / "report.json"));
  EXPECT_TRUE(report["stages"].contains("evaluate"));
  EXPECT_TRUE(fs::exists(ws / "eval" / "report.html"));
  EXPECT_TRUE(fs::exists(ws / "eval" / "distances.ply"));
}
