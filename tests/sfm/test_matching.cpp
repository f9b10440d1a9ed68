#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <numeric>
#include <random>

#include "metricsfm/features.hpp"
#include "metricsfm/io/database.hpp"
#include "metricsfm/sfm/descriptor_dots.hpp"
#include "metricsfm/sfm/matching.hpp"
#include "metricsfm/synth.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

// Images of one camera (its focal length as a prior) with their features, named "folder/file"
// after the folder above each image's; their ids in order.
std::vector<std::uint32_t> WriteImagesWithFeatures(Database& db, const Camera& camera, const std::vector<fs::path>& images) {
  db.WriteCamera({camera, true});
  std::vector<std::uint32_t> ids;
  std::vector<FeatureJob> jobs;
  for (const fs::path& p : images) {
    DatabaseImage im;
    im.name = p.parent_path().parent_path().filename().string() + "/" + p.filename().string();
    im.camera_id = 1;
    ids.push_back(db.WriteImage(im));
    jobs.push_back({ids.back(), p});
  }
  ExtractFeatures(jobs, db, {});
  return ids;
}

}  // namespace

TEST(Matching, PairLists) {
  const std::vector<std::uint32_t> ids = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  EXPECT_EQ(ExhaustivePairs(ids).size(), 45u);
  const auto seq = SequentialPairs(ids, 2, false);
  EXPECT_EQ(seq.size(), 9u + 8u);
  EXPECT_EQ(seq.front(), std::make_pair(1u, 2u));
  // Quadratic overlap adds pairs 4 and 8 apart (2 * overlap, doubling).
  const auto quad = SequentialPairs(ids, 2, true);
  EXPECT_EQ(quad.size(), 17u + 6u + 2u);
  EXPECT_NE(std::find(quad.begin(), quad.end(), std::make_pair(1u, 9u)), quad.end());
}

TEST(Matching, DescriptorDotsAgreeWithTheirDefinition) {
  // Odd sizes: an unpaired last row of a, columns of b beyond the last block of four, one tile and a part.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (const auto& [na, nb] : {std::pair<std::size_t, std::size_t>{37, 83}, {1, 1}, {2, 4}, {130, 67}}) {
    std::vector<float> a(na * 128), b(nb * 128);
    for (auto& v : a) v = u(rng);
    for (auto& v : b) v = u(rng);
    std::vector<float> fast(na * nb, -9.f), portable(na * nb, -9.f);
    DescriptorDots(a.data(), na, b.data(), nb, fast.data());
    DescriptorDots(a.data(), na, b.data(), nb, portable.data(), DotKernel::kPortable);
    for (std::size_t i = 0; i < na; ++i)
      for (std::size_t j = 0; j < nb; ++j) {
        double exact = 0;
        for (std::size_t k = 0; k < 128; ++k) exact += double(a[i * 128 + k]) * b[j * 128 + k];
        ASSERT_NEAR(fast[i * nb + j], exact, 1e-4) << na << "x" << nb << " at " << i << "," << j;
        ASSERT_NEAR(portable[i * nb + j], exact, 1e-4) << na << "x" << nb << " at " << i << "," << j;
      }
  }
  std::printf("AVX2 kernel in use: %s\n", DescriptorDotsUseAvx2() ? "yes" : "no");
}

TEST(Matching, RecoversAPermutationOfNoisyDescriptors) {
  test::TempDir dir;
  Database db(dir / "db.db");
  db.WriteCamera({MakeCamera(CameraModelId::kSimpleRadial, 1000, 1000, 800), false});
  DatabaseImage a, b;
  a.name = "a";
  a.camera_id = 1;
  b.name = "b";
  b.camera_id = 1;
  const auto ia = db.WriteImage(a), ib = db.WriteImage(b);
  // 300 random descriptors; image b holds them shuffled with noise, at the projections of
  // random 3D points into a second camera, plus 100 unrelated distractors.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> byte(0, 60);
  std::normal_distribution<double> noise(0, 2);
  const int n = 300;
  Descriptors da, dbb;
  Keypoints ka, kb;
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<std::array<std::uint8_t, 128>> base(n);
  for (auto& d : base)
    for (auto& v : d) v = static_cast<std::uint8_t>(byte(rng));
  const Camera cam = MakeCamera(CameraModelId::kSimpleRadial, 1000, 1000, 800);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_real_distribution<float> pos(10, 990);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.15, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(-0.5, 0.05, 0.1);
  std::vector<std::array<float, 2>> pts(n), pts_b(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d X(u(rng), u(rng), 4 + u(rng));
    const Eigen::Vector2d p1 = *cam.Project(X), p2 = *cam.Project(R * X + t);
    pts[static_cast<std::size_t>(i)] = {static_cast<float>(p1.x()), static_cast<float>(p1.y())};
    pts_b[static_cast<std::size_t>(i)] = {static_cast<float>(p2.x()), static_cast<float>(p2.y())};
  }
  for (int i = 0; i < n; ++i) {
    da.data.insert(da.data.end(), base[static_cast<std::size_t>(i)].begin(), base[static_cast<std::size_t>(i)].end());
    ka.data.insert(ka.data.end(), {pts[static_cast<std::size_t>(i)][0], pts[static_cast<std::size_t>(i)][1], 1, 0});
  }
  for (int k = 0; k < n; ++k) {
    const int i = perm[static_cast<std::size_t>(k)];
    for (int c = 0; c < 128; ++c)
      dbb.data.push_back(static_cast<std::uint8_t>(std::clamp(base[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)] + noise(rng), 0.0, 255.0)));
    kb.data.insert(kb.data.end(), {pts_b[static_cast<std::size_t>(i)][0], pts_b[static_cast<std::size_t>(i)][1], 1, 0});
  }
  for (int k = 0; k < 100; ++k) {
    for (int c = 0; c < 128; ++c) dbb.data.push_back(static_cast<std::uint8_t>(byte(rng)));
    kb.data.insert(kb.data.end(), {pos(rng), pos(rng), 1, 0});
  }
  db.WriteKeypoints(ia, ka);
  db.WriteDescriptors(ia, da);
  db.WriteKeypoints(ib, kb);
  db.WriteDescriptors(ib, dbb);
  const MatchStats s = MatchAndVerify(db, {{ia, ib}}, {});
  EXPECT_EQ(s.verified, 1u);
  const auto g = db.ReadTwoViewGeometry(ia, ib);
  ASSERT_TRUE(g);
  EXPECT_GE(g->inlier_matches.size(), 290u);
  for (const auto& m : g->inlier_matches) EXPECT_EQ(perm[m[1]], static_cast<int>(m[0])) << "a wrong match survived";
  EXPECT_EQ(g->config, TwoViewConfig::kUncalibrated) << "no focal prior: fundamental matrix only";
  EXPECT_EQ(db.ReadMatches(ia, ib).size(), s.raw_matches);
}

TEST(Matching, ConsecutiveViewsOfARoomVerifyAndUnrelatedViewsDoNot) {
  test::TempDir dir;
  // Two frames of a slow "video" half a second apart: about 30 cm of walking.
  SynthConfig cfg = SynthPreset("demo");
  cfg.seed = 4;
  cfg.path = CapturePath::kVideo;
  cfg.video_fps = 2;
  cfg.num_images = 2;
  const SynthScene scene = GenerateScene(cfg);
  WriteSynthDataset(cfg, dir / "room");
  SynthConfig other = cfg;
  other.seed = 9;
  other.path = CapturePath::kWalk;
  other.num_images = 1;
  WriteSynthDataset(other, dir / "other");

  Database db(dir / "db.db");
  // The true focal length as a prior: pairs can be verified as calibrated.
  WriteImagesWithFeatures(db, scene.camera,
                          {dir / "room/images/frame_0000.jpg", dir / "room/images/frame_0001.jpg", dir / "other/images/img_0000.jpg"});
  const MatchStats s = MatchAndVerify(db, ExhaustivePairs({1, 2, 3}), {});
  EXPECT_EQ(s.pairs, 3u);
  const auto near = db.ReadTwoViewGeometry(1, 2);
  ASSERT_TRUE(near);
  EXPECT_EQ(near->config, TwoViewConfig::kCalibrated);
  EXPECT_GE(near->inlier_matches.size(), 50u);
  for (std::uint32_t unrelated : {1u, 2u}) {
    const auto g = db.ReadTwoViewGeometry(unrelated, 3);
    EXPECT_TRUE(!g || g->inlier_matches.size() < 15u) << "two different rooms must not verify";
  }
}

TEST(Matching, ATileOfImagesAtATimeGivesTheSameMatches) {
  test::TempDir dir;
  SynthConfig cfg = SynthPreset("demo");
  cfg.seed = 4;
  cfg.path = CapturePath::kVideo;
  cfg.video_fps = 4;
  cfg.num_images = 6;
  cfg.width = 320;
  cfg.height = 240;
  WriteSynthDataset(cfg, dir / "room");
  std::vector<fs::path> frames;
  for (int i = 0; i < cfg.num_images; ++i) frames.push_back(dir / "room" / "images" / ("frame_000" + std::to_string(i) + ".jpg"));
  Database all(dir / "all.db"), tiled(dir / "tiled.db");
  const std::vector<std::uint32_t> ids = WriteImagesWithFeatures(all, GenerateScene(cfg).camera, frames);
  EXPECT_EQ(WriteImagesWithFeatures(tiled, GenerateScene(cfg).camera, frames), ids);
  const auto pairs = ExhaustivePairs(ids);
  const MatchStats a = MatchAndVerify(all, pairs, {});
  MatchOptions small;
  small.max_images_held = 2;
  const MatchStats t = MatchAndVerify(tiled, pairs, small);
  EXPECT_EQ(a.most_images_held, 6u);
  EXPECT_EQ(a.images_read, 6u);
  EXPECT_EQ(t.most_images_held, 2u);
  EXPECT_GT(t.images_read, 6u) << "images read again for each tile";
  EXPECT_EQ(t.verified, a.verified);
  EXPECT_GT(a.verified, 5u);
  for (const auto& [i, j] : pairs) {
    EXPECT_EQ(tiled.ReadMatches(i, j), all.ReadMatches(i, j)) << i << "-" << j;
    const auto ga = all.ReadTwoViewGeometry(i, j), gt = tiled.ReadTwoViewGeometry(i, j);
    ASSERT_EQ(static_cast<bool>(ga), static_cast<bool>(gt));
    if (ga) {
      EXPECT_EQ(ga->inlier_matches.size(), gt->inlier_matches.size()) << i << "-" << j;
    }
  }
}
