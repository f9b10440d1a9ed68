// LAS 1.4 written by WriteLas: the header's fields checked byte by byte against the ASPRS R15
// layout by this test's own decoding (not by the reader in src/eval), then the whole cloud read
// back by that reader.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "metricsfm/eval.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "support/test_util.hpp"

namespace metricsfm {
namespace {

template <typename T>
T At(const std::string& bytes, std::size_t offset) {
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof(T));
  return v;
}

PointCloud Room() {
  PointCloud c;
  for (int i = 0; i < 1000; ++i) {
    c.positions.emplace_back(-2.5f + 0.00731f * static_cast<float>(i), 1.25f + 0.0017f * static_cast<float>(i % 37),
                             0.0031f * static_cast<float>(i % 811));
    c.colors.push_back({static_cast<std::uint8_t>(i % 256), static_cast<std::uint8_t>(255 - i % 256), 7});
  }
  return c;
}

TEST(Las, HeaderAndFirstPointFollowTheSpecification) {
  test::TempDir tmp;
  const PointCloud cloud = Room();
  WritePointCloud(cloud, tmp / "cloud.las");
  const std::string b = ReadFileToString(tmp / "cloud.las");
  ASSERT_EQ(b.size(), 375u + 26u * cloud.size());
  EXPECT_EQ(b.substr(0, 4), "LASF");
  EXPECT_EQ(b[24], 1);
  EXPECT_EQ(b[25], 4);
  EXPECT_EQ(At<std::uint16_t>(b, 94), 375);          // header size
  EXPECT_EQ(At<std::uint32_t>(b, 96), 375u);         // offset to the points
  EXPECT_EQ(At<std::uint32_t>(b, 100), 0u);          // no VLRs
  EXPECT_EQ(b[104], 2);                              // point data record format 2
  EXPECT_EQ(At<std::uint16_t>(b, 105), 26);
  EXPECT_EQ(At<std::uint32_t>(b, 107), 1000u);       // legacy count, allowed for format 2
  EXPECT_EQ(At<std::uint64_t>(b, 247), 1000u);       // the 1.4 count
  EXPECT_EQ(At<std::uint64_t>(b, 255), 1000u);       // all first returns
  EXPECT_DOUBLE_EQ(At<double>(b, 131), 1e-4);
  EXPECT_DOUBLE_EQ(At<double>(b, 155), -3.0);        // x offset: the whole metre below the minimum
  EXPECT_NEAR(At<double>(b, 187), -2.5, 1e-6);       // min x
  EXPECT_NEAR(At<double>(b, 179), -2.5 + 0.00731 * 999, 1e-4);  // max x
  // The first record: x = (-2.5 - (-3)) / 1e-4 steps, return 1 of 1, colour 0 255 7 in 16 bits.
  EXPECT_EQ(At<std::int32_t>(b, 375), 5000);
  EXPECT_EQ(b[375 + 14], 0x09);
  EXPECT_EQ(At<std::uint16_t>(b, 375 + 20), 0);
  EXPECT_EQ(At<std::uint16_t>(b, 375 + 22), 65535);
  EXPECT_EQ(At<std::uint16_t>(b, 375 + 24), 7 * 257);
}

TEST(Las, TheCloudReadsBackToATenthOfAMillimetreWithItsColours) {
  test::TempDir tmp;
  const PointCloud cloud = Room();
  WriteLas(cloud, tmp / "cloud.las");
  const PointCloud back = ReadLas(tmp / "cloud.las");
  ASSERT_EQ(back.size(), cloud.size());
  ASSERT_TRUE(back.has_colors());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_LT((back.positions[i] - cloud.positions[i]).cwiseAbs().maxCoeff(), 0.6e-4f) << i;
    ASSERT_EQ(back.colors[i], cloud.colors[i]) << i;
  }
  EXPECT_THROW(WriteLas(PointCloud{}, tmp / "empty.las"), Error);
  EXPECT_FALSE(std::filesystem::exists(tmp / "empty.las"));
}

}  // namespace
}  // namespace metricsfm
