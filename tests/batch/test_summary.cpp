// The summary across scenes: summary.json, the --status table and summary.html.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "metricsfm/batch.hpp"
#include "metricsfm/report.hpp"

namespace metricsfm {
namespace {

std::vector<SceneStatus> ThreeScenes() {
  SceneStatus done, refused, failed, running;
  done.id = "kitchen";
  done.state = SceneState::kDone;
  done.exit_code = 0;
  done.scale = 0.5;
  done.scale_sigma = 0.01;  // 2 %
  done.scale_error_pct = -1.5;
  done.f1_5cm = 0.61;
  done.job = "slurm 7_0";
  done.seconds = 42;
  refused.id = "hall";
  refused.state = SceneState::kRefused;
  refused.exit_code = 5;
  refused.reason = "scale undetermined: no furniture";
  failed.id = "attic";
  failed.state = SceneState::kFailed;
  failed.exit_code = 3;
  failed.reason = "bad input: /x: only one readable image";
  failed.last_log_line = "ingest 1/1";
  running.id = "office";
  running.state = SceneState::kRunning;
  running.reason = "dense 3/14";
  running.scale = 0.4;
  running.scale_sigma = 0.004;
  running.scale_error_pct = 3.0;  // outside its 1.96 sigma (0.78 %)
  return {done, refused, failed, running};
}

TEST(BatchSummary, JsonCountsEveryStateAndWritesAbsentFiguresAsNull) {
  const auto j = nlohmann::json::parse(BatchSummaryJson(ThreeScenes(), "2026-12-17T00:00:00Z"));
  EXPECT_EQ(j["counts"]["done"], 1);
  EXPECT_EQ(j["counts"]["refused"], 1);
  EXPECT_EQ(j["counts"]["failed"], 1);
  EXPECT_EQ(j["counts"]["running"], 1);
  EXPECT_EQ(j["counts"]["queued"], 0);
  ASSERT_EQ(j["scenes"].size(), 4u);
  EXPECT_EQ(j["scenes"][0]["status"], "done");
  EXPECT_DOUBLE_EQ(j["scenes"][0]["scale_sigma"].get<double>(), 0.01);
  EXPECT_TRUE(j["scenes"][1]["scale"].is_null());
  EXPECT_EQ(j["scenes"][1]["reason"], "scale undetermined: no furniture");
  EXPECT_EQ(j["scenes"][2]["exit_code"], 3);
  EXPECT_TRUE(j["scenes"][3]["exit_code"].is_null());
}

TEST(BatchSummary, TheTableGivesEachSceneItsStateAndWhy) {
  const std::string t = BatchStatusTable(ThreeScenes());
  EXPECT_NE(t.find("kitchen  done        0    0.5000    2.00    -1.50  0.610  slurm 7_0, 42 s"), std::string::npos) << t;
  EXPECT_NE(t.find("refused     5"), std::string::npos) << t;
  EXPECT_NE(t.find("bad input: /x: only one readable image | last log line: ingest 1/1"), std::string::npos) << t;
  EXPECT_NE(t.find("running"), std::string::npos) << t;
}

TEST(BatchSummary, ThePagePlotsEvaluatedScenesAndReloadsWhileScenesRun) {
  const std::string live = RenderBatchSummary(ThreeScenes(), "now");
  EXPECT_NE(live.find("http-equiv='refresh'"), std::string::npos);
  std::size_t rows = 0, points = 0;
  for (std::size_t p = 0; (p = live.find("<tr class='scene'", p)) != std::string::npos; ++p) ++rows;
  for (std::size_t p = 0; (p = live.find("<circle", p)) != std::string::npos; ++p) ++points;
  EXPECT_EQ(rows, 4u);
  EXPECT_EQ(points, 2u);  // kitchen and office have a scale error and a sigma
  EXPECT_NE(live.find("here 1 of 2 are"), std::string::npos);  // office's 3 % error is beyond 1.96 x its 1 % sigma
  auto finished = ThreeScenes();
  finished.pop_back();
  const std::string page = RenderBatchSummary(finished, "now");
  EXPECT_EQ(page.find("http-equiv='refresh'"), std::string::npos);
  EXPECT_NE(page.find("data-status='failed'"), std::string::npos);
}

}  // namespace
}  // namespace metricsfm
