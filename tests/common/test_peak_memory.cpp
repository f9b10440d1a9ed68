// Peak memory per stage: this process's high-water mark follows what it touched and starts again
// at a reset; the programs it ran count through their reported peaks.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "metricsfm/peak_memory.hpp"

using namespace metricsfm;

TEST(PeakMemory, FollowsWhatWasTouchedAndStartsAgainAtAReset) {
  const bool resets = ResetPeakMemory();
  const double before = PeakMemoryMb();
  EXPECT_GT(before, 0.0) << "/proc/self/status has no VmHWM";
  {
    constexpr std::size_t kBytes = 300u << 20;
    std::unique_ptr<char[]> block(new char[kBytes]);
    std::memset(block.get(), 1, kBytes);  // resident, not just reserved
    EXPECT_GE(PeakMemoryMb(), before + 290) << "300 MiB touched";
    EXPECT_EQ(block[kBytes / 2], 1);
  }
  const double after_free = PeakMemoryMb();
  EXPECT_GE(after_free, before + 290) << "a peak stays until the next window";
  if (!resets) GTEST_SKIP() << "this kernel does not reset the high-water mark (/proc/self/clear_refs)";
  ASSERT_TRUE(ResetPeakMemory());
  EXPECT_LT(PeakMemoryMb(), after_free - 250) << "the freed block is not the new window's";
}

TEST(PeakMemory, AProgramsPeakCountsUntilTheNextWindow) {
  ResetPeakMemory();
  const double own = PeakMemoryMb();
  NoteChildPeakKb(static_cast<long>((own + 1000) * 1024));
  NoteChildPeakKb(1024);  // a smaller one does not lower it
  EXPECT_NEAR(PeakMemoryMb(), own + 1000, 1.0);
  ResetPeakMemory();
  EXPECT_LT(PeakMemoryMb(), own + 100);
}
