// The Ceres refinement and the transforms on their own: a known similarity is recovered from
// floor points, normals and heights; the covariance sigma follows the priors' spread; models
// and clouds transform consistently (camera centres move like points, projections unchanged).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "metricsfm/error.hpp"
#include "metricsfm/io/camera_models.hpp"
#include "metricsfm/geometry/transform.hpp"
#include "metricsfm/refine.hpp"
#include "support/metric_case.hpp"

namespace metricsfm {
namespace {

TEST(Refine, RecoversScaleTiltAndFloor) {
  // Truth: metric = 0.5 * R(tilt) * aligned + (0, 0, 0.02); the estimator's start is 3 % off.
  const double s = 0.5;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  const Eigen::Vector3d t(0, 0, 0.02);
  auto to_aligned = [&](const Eigen::Vector3d& m) { return Eigen::Vector3d(R.transpose() * (m - t) / s); };
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-3, 3);
  std::normal_distribution<double> noise(0, 0.002);
  RefineInputs in;
  for (int i = 0; i < 2000; ++i) in.floor_points.push_back(to_aligned({u(rng), u(rng), noise(rng)}));
  in.floor_sigma_m = 0.002;
  const double heights[] = {0.46, 0.46, 0.74, 0.74, 0.91};
  for (double h : heights) {
    RefineSegment seg;
    seg.centroid = to_aligned({u(rng), u(rng), h});
    seg.normal = R.transpose() * Eigen::Vector3d::UnitZ();
    seg.prior_mean = h;
    seg.rel_sd = 0.02;
    in.segments.push_back(seg);
  }
  in.initial_scale = s * 1.03;
  const RefineResult r = RefineSimilarity(in);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.transform.scale / s, 1.0, 1e-4);
  EXPECT_LT((r.transform.rotation - R).norm(), 1e-3);
  EXPECT_NEAR(r.transform.translation.z(), 0.02, 1e-3);
  EXPECT_LT(r.floor_rms_m, 0.003);
  // Five independent heights of 2 %: sigma of log s = 0.02 / sqrt(5).
  EXPECT_NEAR(r.rel_sigma, 0.02 / std::sqrt(5.0), 0.001);
}

TEST(Refine, NeedsAHeightPrior) {
  RefineInputs in;
  in.floor_points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(RefineSimilarity(in), Error);
}

TEST(Refine, SimilarityComposition) {
  std::mt19937_64 rng(5);
  const Similarity a = test::RandomInputTransform(rng, 0.1, 10), b = test::RandomInputTransform(rng, 0.1, 10);
  const Eigen::Vector3d p(0.3, -1.2, 2.0);
  EXPECT_LT((b.After(a).Apply(p) - b.Apply(a.Apply(p))).norm(), 1e-9 * (1 + b.Apply(a.Apply(p)).norm()));
  const Eigen::Vector4d h = b.After(a).Matrix() * p.homogeneous();
  EXPECT_LT((h.head<3>() - b.Apply(a.Apply(p))).norm(), 1e-9 * (1 + h.norm()));
}

TEST(Refine, TransformModelKeepsProjections) {
  SynthConfig cfg;
  cfg.seed = 3;
  const SynthScene scene = GenerateScene(cfg);
  const Reconstruction truth = test::TruthModel(scene);
  std::mt19937_64 rng(9);
  const Similarity sim = test::RandomInputTransform(rng, 0.05, 20);
  const Reconstruction moved = TransformModel(truth, sim);
  const Eigen::Vector3d X(1.0, 1.5, 0.7);
  for (const auto& [id, im] : truth.images) {
    const Image& m = moved.images.at(id);
    EXPECT_LT((m.ProjectionCenter() - sim.Apply(im.ProjectionCenter())).norm(), 1e-9 * sim.scale * 10);
    const Eigen::Vector3d a = im.RotationWorldToCamera() * X + im.tvec;
    const Eigen::Vector3d b = m.RotationWorldToCamera() * sim.Apply(X) + m.tvec;
    EXPECT_LT((a.hnormalized() - b.hnormalized()).norm(), 1e-9);
  }
}

}  // namespace
}  // namespace metricsfm
