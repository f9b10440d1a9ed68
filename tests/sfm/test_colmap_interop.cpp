// Interoperability with the real colmap program: a database we write is matched and mapped by
// COLMAP, and the model it writes reads back exactly in both formats.
#include <gtest/gtest.h>

#include <regex>

#include "metricsfm/io.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "metricsfm/pipeline/sparse_stage.hpp"
#include "metricsfm/synth.hpp"
#include "support/test_util.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

std::map<std::string, long> AnalyzerCounts(const ColmapRunner& colmap, const fs::path& model, const fs::path& ws) {
  colmap.Run("analyze", "model_analyzer", {"--path", model.string()});
  std::ifstream log(ws / "log" / "analyze.log");
  std::map<std::string, long> counts;
  std::string line;
  static const std::regex kLine(R"((Cameras|Images|Registered images|Points|Observations): (\d+))");
  while (std::getline(log, line)) {
    std::smatch m;
    if (std::regex_search(line, m, kLine)) counts[m[1]] = std::stol(m[2]);
  }
  return counts;
}

}  // namespace

TEST(ColmapInterop, OurDatabaseIsMatchedAndMappedAndTheModelRoundTrips) {
  METRICSFM_REQUIRE_COLMAP();
  test::TempDir ws;
  // Real photos when ../shared is there, else a generated room: this test must run on any clone.
  std::size_t expected_images = 5;
  if (const auto strecha = test::SharedData("strecha_fountain_p11"); !strecha.empty()) {
    // Reduced copies carry no EXIF: the default focal prior of 1.2 x width, which COLMAP refines.
    test::PrepareStrechaImages(strecha / "images", ws / "images", 5, 768);
  } else {
    SynthConfig cfg = SynthPreset("demo");
    cfg.seed = 1;
    WriteSynthDataset(cfg, ws / "scene");
    fs::rename(ws / "scene" / "images", ws / "images");
    expected_images = 30;
  }
  // Our ingest and OpenCV features write the database; COLMAP's matcher and mapper read it.
  SparseOptions opt;
  opt.images = ws / "images";
  opt.matcher = MatcherKind::kExhaustive;
  Workspace workspace(ws.path());
  RunSparse(opt, workspace);
  {
    Database db(ws / "database.db");
    EXPECT_EQ(db.NumRows("keypoints"), expected_images);
    EXPECT_EQ(db.NumRows("matches"), expected_images * (expected_images - 1) / 2) << "every pair";
    EXPECT_GE(db.NumRows("two_view_geometries"), expected_images - 1);
  }
  ASSERT_TRUE(HasModel(ws / "sparse" / "0"));
  const ColmapRunner colmap(ws / "log");

  // Our .bin reader equals COLMAP's own .txt conversion of the same model.
  const Reconstruction bin = ReadModel(ws / "sparse" / "0", ModelFormat::kBinary);
  colmap.Run("to_text", "model_converter",
             {"--input_path", (ws / "sparse" / "0").string(), "--output_path", (ws / "sparse").string(),
              "--output_type", "TXT"});
  const Reconstruction txt = ReadModel(ws / "sparse", ModelFormat::kText);
  EXPECT_EQ(bin.images.size(), expected_images) << "every image registers";
  EXPECT_GT(bin.points3D.size(), 500u);
  EXPECT_EQ(bin, txt) << "binary and text models must hold the same numbers";
  EXPECT_LT(bin.MeanReprojectionError(), 1.5);

  // COLMAP reads our writer's .bin with the same counts.
  WriteModel(bin, ws / "ours", ModelFormat::kBinary);
  const auto counts = AnalyzerCounts(colmap, ws / "ours", ws.path());
  EXPECT_EQ(counts.at("Cameras"), static_cast<long>(bin.cameras.size()));
  EXPECT_EQ(counts.at("Registered images"), static_cast<long>(bin.images.size()));
  EXPECT_EQ(counts.at("Points"), static_cast<long>(bin.points3D.size()));
  EXPECT_EQ(counts.at("Observations"), static_cast<long>(bin.NumObservations()));
}
