// Retrieval for pair selection: the vocabulary, the bags' similarities, the pair lists drawn from
// them, and the ranking on real features of generated rooms.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "metricsfm/features.hpp"
#include "metricsfm/sfm/matching.hpp"
#include "metricsfm/sfm/retrieval.hpp"
#include "metricsfm/synth.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

// n unit rows around `centres` (one centre per row block), noise sd `sd` per coordinate.
DescriptorRows Around(const DescriptorRows& centres, int per_centre, float sd, std::mt19937& rng) {
  std::normal_distribution<float> noise(0.f, sd);
  DescriptorRows rows(centres.rows() * per_centre, 128);
  for (Eigen::Index c = 0; c < centres.rows(); ++c)
    for (int k = 0; k < per_centre; ++k) {
      const Eigen::Index r = c * per_centre + k;
      for (int d = 0; d < 128; ++d) rows(r, d) = centres(c, d) + noise(rng);
      rows.row(r).normalize();
    }
  return rows;
}

DescriptorRows RandomCentres(int n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.f, 1.f);
  DescriptorRows c(n, 128);
  for (Eigen::Index r = 0; r < n; ++r) {
    for (int d = 0; d < 128; ++d) c(r, d) = u(rng);
    c.row(r).normalize();
  }
  return c;
}

}  // namespace

TEST(Retrieval, TheTreeGivesEachClusterItsOwnBranch) {
  std::mt19937 rng(5);
  const DescriptorRows centres = RandomCentres(6, rng);
  const DescriptorRows sample = Around(centres, 200, 0.01f, rng);
  RetrievalOptions opt;
  opt.branching = 6;
  const Vocabulary v = TrainVocabulary(sample, opt);
  ASSERT_EQ(v.coarse.rows(), 6);
  EXPECT_EQ(v.words.rows(), 36) << "200 descriptors a cluster: six words each";
  ASSERT_EQ(v.first_word.size(), 7u);
  const std::vector<int> coarse = NearestCentres(v.coarse, sample, 2);
  const std::vector<int> words = AssignWords(v, sample, 2);
  std::set<int> branches;
  for (Eigen::Index c = 0; c < 6; ++c) {
    const int b = coarse[static_cast<std::size_t>(c * 200)];
    for (int k = 0; k < 200; ++k) {
      const auto i = static_cast<std::size_t>(c * 200 + k);
      ASSERT_EQ(coarse[i], b) << "cluster " << c << " split between branches";
      EXPECT_GE(words[i], v.first_word[static_cast<std::size_t>(b)]);
      EXPECT_LT(words[i], v.first_word[static_cast<std::size_t>(b) + 1]) << "a word outside its branch";
      // The word is the nearest of its branch's words.
      const Eigen::VectorXf d = (v.words.middleRows(v.first_word[b], 6).rowwise() - sample.row(static_cast<Eigen::Index>(i))).rowwise().squaredNorm();
      Eigen::Index nearest = 0;
      d.minCoeff(&nearest);
      EXPECT_EQ(words[i], v.first_word[b] + nearest);
    }
    branches.insert(b);
  }
  EXPECT_EQ(branches.size(), 6u) << "two clusters share a branch";
  // Too few descriptors for the words asked: fewer, at least 8 descriptors each.
  opt.branching = 1000;
  EXPECT_EQ(TrainVocabulary(sample, opt).coarse.rows(), 1200 / 8);
  EXPECT_EQ(TrainVocabulary(sample, opt, 1).words, TrainVocabulary(sample, opt, 1).words) << "deterministic";
}

TEST(Retrieval, WordsInEveryImageCountForNothing) {
  // Images 0-2 share words 10-19, images 3-5 words 20-29; every image holds word 0 a lot.
  std::vector<WordBag> bags;
  for (int i = 0; i < 6; ++i) {
    std::vector<int> words(50, 0);
    const int base = i < 3 ? 10 : 20;
    for (int k = 0; k < 10; ++k) words.push_back(base + (k + i) % 10);
    words.push_back(40 + i);  // a word of its own
    bags.push_back(CountWords(words));
  }
  EXPECT_FLOAT_EQ(bags[0].front().second, std::sqrt(50.f)) << "square-rooted counts";
  Vocabulary v;
  v.words = DescriptorRows::Zero(50, 128);
  SetInverseFrequencies(v, bags);
  EXPECT_EQ(v.idf[0], 0.f);
  EXPECT_NEAR(v.idf[10], std::log(2.0), 1e-6);
  const Eigen::MatrixXf s = BagSimilarities(bags, 50);
  EXPECT_EQ(s(0, 0), 0.f);
  EXPECT_GT(s(0, 1), 0.5f);
  EXPECT_EQ(s(0, 3), 0.f) << "the word every image holds makes no similarity";
  const std::vector<std::uint32_t> ids = {11, 12, 13, 14, 15, 16};
  const ImagePairs pairs = MostSimilarPairs(s, ids, 2);
  EXPECT_EQ(pairs.size(), 6u) << "each group's three pairs, once each";
  for (const auto& [a, b] : pairs) EXPECT_EQ(a < 14, b < 14) << a << "-" << b << " crosses the groups";
  EXPECT_TRUE(MostSimilarPairs(s, ids, 0).empty());
}

TEST(Retrieval, PiecesAndThePairsThatMightJoinThem) {
  const std::vector<std::uint32_t> ids = {1, 2, 3, 4, 5, 6};
  const std::vector<int> piece = ConnectedPieces(ids, {{1, 2}, {3, 2}, {4, 5}, {9, 1}});
  EXPECT_EQ(piece, (std::vector<int>{0, 0, 0, 1, 1, 2})) << "an unknown id joins nothing";
  Eigen::MatrixXf s = Eigen::MatrixXf::Constant(6, 6, 0.1f);
  s.diagonal().setZero();
  auto set = [&](int i, int j, float v) { s(i, j) = s(j, i) = v; };
  set(2, 3, 0.9f);  // 3-4: most similar pair across
  set(1, 4, 0.8f);  // 2-5
  set(0, 5, 0.7f);  // 1-6
  set(0, 1, 0.95f);  // within a piece: never proposed
  const ImagePairs bridge = BridgePairs(s, ids, piece, {{3, 4}}, 1);
  // Piece {1,2,3}: 3-4 is tried, so 2-5; piece {4,5}: 2-5 as well; piece {6}: 1-6.
  EXPECT_EQ(bridge, (ImagePairs{{2, 5}, {1, 6}}));
  EXPECT_TRUE(BridgePairs(s, ids, std::vector<int>(6, 0), {}, 5).empty()) << "one piece: nothing to join";
  EXPECT_EQ(UnionOfPairs({{{2, 1}, {1, 2}}, {{3, 3}, {1, 3}}}), (ImagePairs{{1, 2}, {1, 3}}));
}

TEST(Retrieval, ImagesOutsideTheModelArePairedWithEveryImageNotTriedYet) {
  const std::vector<std::uint32_t> ids = {1, 2, 3, 4, 5};
  const std::set<std::uint32_t> registered = {1, 2, 3};
  // 4-1 was tried (given reversed), 4-5 too; 5 is outside as well, so 4-5 must not come twice.
  const auto pairs = UnregisteredPairs(ids, registered, {{1, 4}, {5, 4}, {1, 2}}, 100);
  ASSERT_TRUE(pairs);
  EXPECT_EQ(*pairs, (ImagePairs{{2, 4}, {3, 4}, {1, 5}, {2, 5}, {3, 5}}));
  const auto none = UnregisteredPairs(ids, {1, 2, 3, 4, 5}, {}, 0);
  ASSERT_TRUE(none) << "all registered: nothing to do, whatever the budget";
  EXPECT_TRUE(none->empty());
  EXPECT_EQ(UnregisteredPairs(ids, registered, {{1, 4}, {5, 4}, {1, 2}}, 5).value().size(), 5u) << "exactly the budget";
  EXPECT_FALSE(UnregisteredPairs(ids, registered, {{1, 4}, {5, 4}, {1, 2}}, 4)) << "over the budget";
}

TEST(Retrieval, LoopPairsReachOnlyBeyondTheSequentialWindow) {
  // Twelve frames of a loop: each most similar to its neighbours in time, and frames 0-1 to 10-11
  // (the loop's end sees its start) a little less so.
  const int n = 12;
  std::vector<std::uint32_t> order;
  for (int i = 0; i < n; ++i) order.push_back(static_cast<std::uint32_t>(100 + i));
  Eigen::MatrixXf s = Eigen::MatrixXf::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j && std::abs(i - j) <= 3) s(i, j) = 0.9f - 0.1f * static_cast<float>(std::abs(i - j));
  auto set = [&](int i, int j, float v) { s(i, j) = s(j, i) = v; };
  set(0, 11, 0.5f);
  set(1, 10, 0.4f);
  set(0, 5, 0.05f);  // faint, but beyond the window: the only candidate frame 5 has
  const ImagePairs loops = LoopPairs(s, order, 1, 3);
  EXPECT_EQ(loops, (ImagePairs{{100, 111}, {101, 110}, {100, 105}}));
  for (const auto& [a, b] : LoopPairs(s, order, 5, 3)) EXPECT_GT(b - a, 3u) << a << "-" << b << " is inside the window";
  EXPECT_TRUE(LoopPairs(s, order, 2, 11).empty()) << "a window of the whole sequence leaves nothing";
  EXPECT_TRUE(LoopPairs(s, order, 0, 3).empty());
}

TEST(Retrieval, ImagesOfOneRoomAreMostSimilarToEachOther) {
  test::TempDir dir;
  Database db(dir / "db.db");
  std::vector<FeatureJob> jobs;
  std::vector<int> room_of;
  for (int room = 0; room < 2; ++room) {
    SynthConfig cfg = SynthPreset("demo");
    cfg.seed = room == 0 ? 3 : 9;
    cfg.num_images = 10;
    cfg.width = 400;
    cfg.height = 300;
    const fs::path out = dir / ("room" + std::to_string(room));
    WriteSynthDataset(cfg, out);
    DatabaseCamera camera;
    camera.camera = GenerateScene(cfg).camera;
    const std::uint32_t camera_id = db.WriteCamera(camera);
    for (const auto& e : fs::directory_iterator(out / "images")) {
      DatabaseImage im;
      im.name = "room" + std::to_string(room) + "/" + e.path().filename().string();
      im.camera_id = camera_id;
      jobs.push_back({db.WriteImage(im), e.path()});
      room_of.push_back(room);
    }
  }
  FeatureOptions fo;
  fo.max_features = 2000;
  ExtractFeatures(jobs, db, fo);
  RetrievalOptions opt;
  std::vector<DescriptorRows> rows;
  for (const auto& j : jobs) rows.push_back(UnitDescriptors(db.ReadDescriptors(j.image_id)));
  Vocabulary v = TrainVocabulary(StackRows(rows), opt);
  std::vector<WordBag> bags;
  for (const auto& r : rows) bags.push_back(CountWords(AssignWords(v, r, 2)));
  SetInverseFrequencies(v, bags);
  const Eigen::MatrixXf s = BagSimilarities(bags, static_cast<int>(v.words.rows()));
  std::vector<std::uint32_t> ids;
  for (const auto& j : jobs) ids.push_back(j.image_id);
  // The rooms share the generator's materials, as rooms of one flat share a floor and a paint:
  // some words occur in both. Still each image's nearest is of its own room, and most of its three.
  const ImagePairs top1 = MostSimilarPairs(s, ids, 1);
  ASSERT_GE(top1.size(), 10u);
  for (const auto& [a, b] : top1)
    EXPECT_EQ(room_of[a - 1], room_of[b - 1]) << "images " << a << " and " << b << " are of different rooms";
  const ImagePairs top3 = MostSimilarPairs(s, ids, 3);
  const auto same = std::count_if(top3.begin(), top3.end(), [&](const auto& p) { return room_of[p.first - 1] == room_of[p.second - 1]; });
  EXPECT_GE(static_cast<double>(same), 0.85 * static_cast<double>(top3.size())) << same << " of " << top3.size();
}
