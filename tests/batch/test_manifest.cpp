// scenes.csv: RFC 4180 parsing, every row's problems reported at once with its row number.
#include <gtest/gtest.h>

#include <fstream>

#include "metricsfm/batch.hpp"
#include "support/test_util.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

class ManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_ / "room a" / "images");
    fs::create_directories(dir_ / "room_b");
    std::ofstream(dir_ / "walk.mp4") << "x";
    std::ofstream(dir_ / "scan.ply") << "x";
    std::ofstream(dir_ / "poses.txt") << "x";
  }
  Manifest Parse(const std::string& text, const RunOptionsCheck& check = {}) { return ParseManifest(text, dir_.path(), check); }
  test::TempDir dir_;
};

TEST_F(ManifestTest, RowsBecomeScenesWithAbsolutePathsAndSplitOptions) {
  const Manifest m = Parse(
      "id,images,video,reference,reference_poses,options,notes\r\n"
      "a,room a/images,,scan.ply,poses.txt,\"--region US --camera-params 500,500,320,240\",kitchen\r\n"
      "b,,walk.mp4,,,'--priors' \"my table.json\",\"quoted, with a comma and \"\"quotes\"\"\"\r\n"
      ",,,,,,\r\n");
  ASSERT_TRUE(m.problems.empty()) << m.problems.front().Text();
  ASSERT_EQ(m.scenes.size(), 2u);
  EXPECT_EQ(m.scenes[0].id, "a");
  EXPECT_EQ(m.scenes[0].row, 2);
  EXPECT_EQ(m.scenes[0].images, dir_.path() / "room a" / "images");
  EXPECT_EQ(m.scenes[0].reference, dir_.path() / "scan.ply");
  EXPECT_EQ(m.scenes[0].reference_poses, dir_.path() / "poses.txt");
  EXPECT_TRUE(m.scenes[0].evaluates());
  EXPECT_EQ(m.scenes[0].options, (std::vector<std::string>{"--region", "US", "--camera-params", "500,500,320,240"}));
  EXPECT_EQ(m.scenes[1].video, dir_.path() / "walk.mp4");
  EXPECT_TRUE(m.scenes[1].images.empty());
  EXPECT_FALSE(m.scenes[1].evaluates());
  EXPECT_EQ(m.scenes[1].options, (std::vector<std::string>{"--priors", "my table.json"}));
}

TEST_F(ManifestTest, EveryProblemOfEveryRowIsListedWithItsRow) {
  const RunOptionsCheck check = [](const std::vector<std::string>& o) {
    return !o.empty() && o[0] == "--bogus" ? std::string("unknown option --bogus") : std::string();
  };
  const Manifest m = Parse(
      "id,images,video,reference,options\n"
      "a,room_b,,,--bogus\n"
      "a,nowhere,,,\n"
      ",room_b,walk.mp4,,\n"
      "../up,room_b,,missing.ply,\n"
      "c,room_b,,,--workspace elsewhere\n"
      "d,room_b,,,\"--region 'EU\"\n"
      "e,room_b,,,,surplus\n",
      check);
  std::vector<std::string> texts;
  for (const auto& p : m.problems) texts.push_back(p.Text());
  const std::vector<std::string> expected_starts = {
      "row 2, options: unknown option --bogus", "row 3, id: 'a' is also the id of row 2", "row 3, images: no such folder",
      "row 4, id: empty",                       "row 4, video: give images or video, not both",
      "row 5, id: '../up' is not a safe",       "row 5, reference: no such file",
      "row 6, options: --workspace is set by the batch", "row 7, options: unterminated single quote",
      "row 8: 6 fields, the header has 5"};
  ASSERT_EQ(texts.size(), expected_starts.size()) << ::testing::PrintToString(texts);
  for (std::size_t i = 0; i < texts.size(); ++i) EXPECT_EQ(texts[i].rfind(expected_starts[i], 0), 0u) << texts[i];
  EXPECT_TRUE(m.scenes.empty());  // no row was usable
}

TEST_F(ManifestTest, AHeaderWithoutTheNeededColumnsOrAnOpenQuoteIsOneProblem) {
  EXPECT_EQ(Parse("").problems.at(0).Text().rfind("manifest: empty", 0), 0u);
  const Manifest no_id = Parse("name,images\nx,room_b\n");
  ASSERT_EQ(no_id.problems.size(), 1u);
  EXPECT_EQ(no_id.problems[0].Text(), "row 1, id: the header has no such column");
  const Manifest no_input = Parse("id,reference\nx,scan.ply\n");
  ASSERT_EQ(no_input.problems.size(), 1u);
  EXPECT_EQ(no_input.problems[0].column, "images");
  const Manifest open = Parse("id,images\nx,\"room_b\ny,room_b\n");
  ASSERT_EQ(open.problems.size(), 1u);
  EXPECT_EQ(open.problems[0].Text(), "manifest: a quoted field that starts in row 2 is never closed");
  EXPECT_EQ(Parse("id,images\n\n,\n").problems.at(0).message, "no scenes: every row after the header is empty");
}

TEST(ManifestWords, OptionsSplitAsAShellSplitsWords) {
  std::vector<std::string> w;
  std::string error;
  ASSERT_TRUE(SplitOptions(R"(  --a 'b c'  "d \"e\"" f\ g h'i'j )", w, error));
  EXPECT_EQ(w, (std::vector<std::string>{"--a", "b c", "d \"e\"", "f g", "hij"}));
  ASSERT_TRUE(SplitOptions("''", w, error));
  EXPECT_EQ(w, (std::vector<std::string>{""}));
  EXPECT_FALSE(SplitOptions("--a \"b", w, error));
  EXPECT_EQ(error, "unterminated double quote");
}

TEST(ManifestWords, SceneIdsAreSafeFolderNames) {
  for (const char* ok : {"a", "room-1", "Flat_2.kitchen", "0"}) EXPECT_TRUE(IsSafeSceneId(ok)) << ok;
  for (const char* bad : {"", ".", "..", ".hidden", "-rf", "a/b", "a b", "caf\xc3\xa9", "a\\b"})
    EXPECT_FALSE(IsSafeSceneId(bad)) << bad;
  EXPECT_TRUE(IsSafeSceneId(std::string(100, 'x')));
  EXPECT_FALSE(IsSafeSceneId(std::string(101, 'x')));
}

}  // namespace
}  // namespace metricsfm
