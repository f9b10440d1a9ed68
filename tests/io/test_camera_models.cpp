#include <gtest/gtest.h>

#include <random>

#include "metricsfm/io/camera_models.hpp"

using namespace metricsfm;

namespace {

// Small, realistic distortion for each model so that unprojection is well defined.
Camera TestCamera(CameraModelId id) {
  Camera cam = MakeCamera(id, 800, 600, 500.0);
  auto& p = cam.params;
  switch (id) {
    case CameraModelId::kSimpleRadial: p[3] = -0.08; break;
    case CameraModelId::kRadial: p[3] = -0.08; p[4] = 0.02; break;
    case CameraModelId::kOpenCV: p[1] = 510; p[4] = -0.1; p[5] = 0.03; p[6] = 0.001; p[7] = -0.0005; break;
    case CameraModelId::kOpenCVFisheye: p[4] = 0.02; p[5] = -0.01; p[6] = 0.003; p[7] = -0.001; break;
    case CameraModelId::kFullOpenCV:
      p[4] = -0.1; p[5] = 0.03; p[6] = 0.001; p[7] = -0.0005; p[8] = 0.001; p[9] = 0.01; p[10] = 0.002; p[11] = 0.0005;
      break;
    case CameraModelId::kFOV: p[4] = 0.9; break;
    case CameraModelId::kSimpleRadialFisheye: p[3] = 0.03; break;
    case CameraModelId::kRadialFisheye: p[3] = 0.03; p[4] = -0.005; break;
    case CameraModelId::kThinPrismFisheye:
      p[4] = 0.02; p[5] = -0.01; p[6] = 0.001; p[7] = -0.001; p[8] = 0.001; p[9] = 0.0005; p[10] = 0.001; p[11] = -0.001;
      break;
    default: break;
  }
  return cam;
}

}  // namespace

TEST(CameraModels, ElevenModelsWithCOLMAPIdsAndLayouts) {
  ASSERT_EQ(CameraModels().size(), 11u);
  EXPECT_EQ(FindCameraModel(0)->name, "SIMPLE_PINHOLE");
  EXPECT_EQ(FindCameraModel(2)->name, "SIMPLE_RADIAL");
  EXPECT_EQ(FindCameraModel(4)->num_params, 8);
  EXPECT_EQ(FindCameraModel(6)->num_params, 12);
  EXPECT_EQ(FindCameraModel(7)->name, "FOV");
  EXPECT_EQ(FindCameraModel(10)->name, "THIN_PRISM_FISHEYE");
  EXPECT_EQ(FindCameraModel("RADIAL_FISHEYE")->id, CameraModelId::kRadialFisheye);
  EXPECT_FALSE(FindCameraModel(11));
  EXPECT_FALSE(FindCameraModel(-1));
  EXPECT_FALSE(FindCameraModel("PANORAMA"));
  for (const auto& m : CameraModels()) {
    // The parameter name list has as many entries as the model has parameters.
    const auto commas = std::count(m.params.begin(), m.params.end(), ',');
    EXPECT_EQ(commas + 1, m.num_params) << m.name;
  }
}

TEST(CameraModels, PinholeProjectionByHand) {
  Camera cam = MakeCamera(CameraModelId::kPinhole, 640, 480, 500);
  cam.params[1] = 400;  // fy
  const auto px = cam.Project({0.2, -0.1, 2.0});
  ASSERT_TRUE(px);
  EXPECT_DOUBLE_EQ(px->x(), 500 * 0.1 + 320);
  EXPECT_DOUBLE_EQ(px->y(), 400 * -0.05 + 240);
  EXPECT_FALSE(cam.Project({0, 0, -1})) << "behind the camera";
}

TEST(CameraModels, SimpleRadialDistortionByHand) {
  Camera cam = MakeCamera(CameraModelId::kSimpleRadial, 800, 600, 500);
  cam.params[3] = 0.1;
  // u = 0.3, v = 0.4, r2 = 0.25: distorted = 0.3 * 1.025, 0.4 * 1.025.
  const auto px = cam.Project({0.3, 0.4, 1.0});
  EXPECT_NEAR(px->x(), 400 + 500 * 0.3075, 1e-12);
  EXPECT_NEAR(px->y(), 300 + 500 * 0.41, 1e-12);
}

TEST(CameraModels, OpenCVFisheyeByHand) {
  Camera cam = MakeCamera(CameraModelId::kOpenCVFisheye, 800, 600, 300);
  cam.params[4] = 0.1;
  const double r = 1.0, theta = std::atan(r), theta_d = theta * (1 + 0.1 * theta * theta);
  const auto px = cam.Project({1.0, 0.0, 1.0});
  EXPECT_NEAR(px->x(), 400 + 300 * theta_d, 1e-12);
  EXPECT_NEAR(px->y(), 300, 1e-12);
}

TEST(CameraModels, ProjectUnprojectRoundTripEveryModel) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> px(20, 780), py(20, 580);
  for (const auto& info : CameraModels()) {
    const Camera cam = TestCamera(info.id);
    ASSERT_TRUE(cam.ParamsValid()) << info.name;
    double worst = 0;
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d pixel(px(rng), py(rng));
      const Eigen::Vector3d ray = cam.Unproject(pixel);
      const auto back = cam.Project(ray * 3.0);
      ASSERT_TRUE(back) << info.name;
      worst = std::max(worst, (*back - pixel).norm());
    }
    EXPECT_LT(worst, 1e-6) << info.name << " worst round-trip error " << worst << " px";
  }
}

TEST(CameraModels, DistortionChangesOffCentrePixels) {
  // Guards against a model silently ignoring its distortion parameters.
  for (const auto& info : CameraModels()) {
    if (info.id == CameraModelId::kSimplePinhole || info.id == CameraModelId::kPinhole) continue;
    const Camera cam = TestCamera(info.id);
    Camera plain = MakeCamera(CameraModelId::kPinhole, 800, 600, 500);
    plain.params[1] = cam.params.size() > 1 && info.params.substr(0, 2) == "fx" ? cam.params[1] : 500;
    const auto a = cam.Project({0.5, 0.4, 1.0});
    const auto b = plain.Project({0.5, 0.4, 1.0});
    EXPECT_GT((*a - *b).norm(), 0.1) << info.name;
  }
}

TEST(CameraModels, ParamsValidRejectsWrongCountAndNaN) {
  Camera cam = MakeCamera(CameraModelId::kOpenCV, 10, 10, 5);
  EXPECT_TRUE(cam.ParamsValid());
  cam.params.pop_back();
  EXPECT_FALSE(cam.ParamsValid());
  cam = MakeCamera(CameraModelId::kOpenCV, 10, 10, 5);
  cam.params[4] = std::nan("");
  EXPECT_FALSE(cam.ParamsValid());
}
