#include "forsense3d/measure/scanlines.hpp"

#include <gtest/gtest.h>

namespace forsense3d {
namespace {

TEST(ChooseScanAxis, RowsForLandscapeColumnsForPortrait) {
  EXPECT_EQ(ChooseScanAxis({0.1, 0.99, 0.0}), ScanAxis::kRows);
  EXPECT_EQ(ChooseScanAxis({0.99, 0.1, 0.0}), ScanAxis::kColumns);
  EXPECT_EQ(ChooseScanAxis({-0.9, 0.3, 0.1}), ScanAxis::kColumns);
}

TEST(LongestRuns, FindsTheLongestRunPerLineAndBridgesShortGaps) {
  const int w = 12, h = 2;
  std::vector<uint8_t> mask(w * h, 0), gap(w * h, 0);
  // Row 0: runs [1,2] and [5,10] with a 2-pixel bridgeable gap at 7-8 inside the second.
  for (int u : {1, 2, 5, 6, 9, 10}) mask[u] = 1;
  gap[7] = gap[8] = 1;
  // Row 1: a single pixel.
  mask[w + 4] = 1;
  const ScanGrid rows{ScanAxis::kRows, w, h};
  std::vector<ScanRun> plain = LongestRuns(rows, mask);
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(plain[0].first, 1);  // [1,2] and [5,6] tie at 2: the first stays
  EXPECT_EQ(plain[0].last, 2);
  EXPECT_EQ(plain[1].first, 4);
  EXPECT_EQ(plain[1].length(), 1);
  std::vector<ScanRun> bridged = LongestRuns(rows, mask, &gap, 2);
  EXPECT_EQ(bridged[0].first, 5);
  EXPECT_EQ(bridged[0].last, 10);
  EXPECT_EQ(LongestRuns(rows, mask, &gap, 1)[0].last, 2);  // gap too long for 1
}

TEST(LongestRuns, WalksColumnsWhenAsked) {
  const int w = 3, h = 5;
  std::vector<uint8_t> mask(w * h, 0);
  for (int v = 1; v <= 3; ++v) mask[v * w + 2] = 1;
  const ScanGrid cols{ScanAxis::kColumns, w, h};
  const std::vector<ScanRun> runs = LongestRuns(cols, mask);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].line, 2);
  EXPECT_EQ(runs[0].first, 1);
  EXPECT_EQ(runs[0].last, 3);
  int u, v;
  cols.Pixel(2, 3, &u, &v);
  EXPECT_EQ(u, 2);
  EXPECT_EQ(v, 3);
}

}  // namespace
}  // namespace forsense3d
