#include <gtest/gtest.h>

#include <cstdio>

#include "metricsfm/error.hpp"
#include "metricsfm/progress.hpp"

using namespace metricsfm;

TEST(Progress, PlainLineHasStageCountElapsedAndEta) {
  const std::string line = Progress::Format("features", 10, 40, 20.0, false);
  EXPECT_EQ(line, "features 10/40 ( 25%) elapsed 00:20 ETA 01:00");
}

TEST(Progress, BarOnTerminal) {
  const std::string line = Progress::Format("dense", 20, 40, 65.0, true);
  EXPECT_NE(line.find("[############............]"), std::string::npos) << line;
  EXPECT_NE(line.find("20/40"), std::string::npos);
  EXPECT_NE(line.find("ETA 01:05"), std::string::npos) << line;
}

TEST(Progress, UnknownTotalShowsCountOnly) {
  EXPECT_EQ(Progress::Format("frames", 7, 0, 3725.0, false), "frames 7 elapsed 1:02:05");
}

TEST(Progress, NoEtaBeforeFirstItem) {
  EXPECT_NE(Progress::Format("mapping", 0, 5, 1.0, false).find("ETA --:--"), std::string::npos);
}

TEST(Progress, WritesPlainLinesToAFile) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    Progress p("matching", 3, f);
    p.Advance();
    p.Advance(2);
  }  // destructor prints the final line
  std::rewind(f);
  char buf[256] = {};
  std::string all;
  while (std::fgets(buf, sizeof buf, f)) all += buf;
  std::fclose(f);
  EXPECT_NE(all.find("matching 3/3 (100%)"), std::string::npos) << all;
  EXPECT_EQ(all.find('\r'), std::string::npos) << "no carriage returns in a log";
}

TEST(Error, ExitCodesAreDistinct) {
  const ErrorKind kinds[] = {ErrorKind::kInternal, ErrorKind::kUsage, ErrorKind::kBadInput,
                             ErrorKind::kReconstructionFailed, ErrorKind::kScaleUndetermined,
                             ErrorKind::kExternalTool, ErrorKind::kBusy, ErrorKind::kInterrupted};
  for (auto a : kinds)
    for (auto b : kinds)
      if (a != b) {
        EXPECT_NE(ExitCode(a), ExitCode(b));
      }
  EXPECT_EQ(ExitCode(ErrorKind::kUsage), 2);
  EXPECT_EQ(ExitCode(ErrorKind::kBadInput), 3);
}

TEST(Error, BadInputNamesFileAndPlace) {
  try {
    ThrowBadInput("/x/points3D.bin", "byte 12", "file ends in the middle of a track");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
    EXPECT_STREQ(e.what(), "/x/points3D.bin (byte 12): file ends in the middle of a track");
  }
}
