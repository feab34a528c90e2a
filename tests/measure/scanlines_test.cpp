#include "forsense3d/measure/scanlines.hpp"

#include <gtest/gtest.h>

#include <limits>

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

TEST(LongestRuns, FindARunWhereverItLiesInTheRow) {
  // A row not a whole number of eight-byte words long: a run of one or two pixels at every
  // position, alone in the mask, is found in rows and in columns.
  const int w = 37, h = 5;
  for (int len : {1, 2})
    for (int u = 0; u + len <= w; ++u) {
      std::vector<uint8_t> mask(w * h, 0);
      for (int k = 0; k < len; ++k) mask[2 * w + u + k] = 1;
      const std::vector<ScanRun> rows = LongestRuns(ScanGrid{ScanAxis::kRows, w, h}, mask);
      ASSERT_EQ(rows.size(), 1u) << u;
      EXPECT_EQ(rows[0].line, 2);
      EXPECT_EQ(rows[0].first, u);
      EXPECT_EQ(rows[0].last, u + len - 1);
      const std::vector<ScanRun> cols = LongestRuns(ScanGrid{ScanAxis::kColumns, w, h}, mask);
      ASSERT_EQ(cols.size(), static_cast<size_t>(len)) << u;
      EXPECT_EQ(cols[0].line, u);
      EXPECT_EQ(cols[0].first, 2);
    }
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

TEST(TrunkRuns, BridgesSpeckleAtTheStemsDepthButNotTheBackground) {
  // Trunk pixels 1-10 on each row at 2 m, with a 2-pixel gap at 5-6 that the trunk mask
  // missed: at the stem's depth (row 0), without depth (row 1), on the background (row 2).
  const int w = 12, h = 3;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  OrganisedCloud cloud;
  cloud.width_px = w;
  cloud.height_px = h;
  cloud.points_in_camera.assign(w * h, Eigen::Vector3f(0.0f, 0.0f, 6.0f));
  std::vector<uint8_t> trunk(w * h, 0);
  for (int v = 0; v < h; ++v)
    for (int u = 1; u <= 10; ++u) {
      cloud.points_in_camera[v * w + u] = Eigen::Vector3f(0.0f, 0.0f, 2.0f + 0.002f * u);
      trunk[v * w + u] = u < 5 || u > 6;
    }
  cloud.points_in_camera[w + 5] = cloud.points_in_camera[w + 6] = Eigen::Vector3f(nan, nan, nan);
  cloud.points_in_camera[2 * w + 5] = cloud.points_in_camera[2 * w + 6] =
      Eigen::Vector3f(0.0f, 0.0f, 6.0f);
  const std::vector<ScanRun> runs = TrunkRuns(cloud, trunk, ScanAxis::kRows);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].first, 1);
  EXPECT_EQ(runs[0].last, 10);
  EXPECT_EQ(runs[1].first, 1);
  EXPECT_EQ(runs[1].last, 10);
  EXPECT_EQ(runs[2].first, 1);  // two runs of 4: the first stays
  EXPECT_EQ(runs[2].last, 4);
  // A gap longer than kMaxRunGapPx ends the run even at the stem's depth.
  std::vector<uint8_t> long_gap(w * h, 0);
  OrganisedCloud wide = cloud;
  wide.width_px = 2 * kMaxRunGapPx + 4;
  wide.height_px = 1;
  wide.points_in_camera.assign(static_cast<size_t>(wide.width_px), Eigen::Vector3f(0, 0, 2.0f));
  long_gap.assign(static_cast<size_t>(wide.width_px), 0);
  long_gap[0] = long_gap[1] = 1;
  long_gap[static_cast<size_t>(kMaxRunGapPx + 3)] = 1;
  const std::vector<ScanRun> split = TrunkRuns(wide, long_gap, ScanAxis::kRows);
  ASSERT_EQ(split.size(), 1u);
  EXPECT_EQ(split[0].last, 1);
  // Exactly kMaxRunGapPx pixels at the stem's depth still join.
  long_gap[static_cast<size_t>(kMaxRunGapPx + 3)] = 0;
  long_gap[static_cast<size_t>(kMaxRunGapPx + 2)] = 1;
  EXPECT_EQ(TrunkRuns(wide, long_gap, ScanAxis::kRows)[0].last, kMaxRunGapPx + 2);
  // A ramp between two surfaces 1 m apart is not one surface, though the gap follows it.
  for (int u = 0; u < wide.width_px; ++u)
    wide.points_in_camera[static_cast<size_t>(u)].z() = 2.0f + 1.0f * u / (kMaxRunGapPx + 2);
  EXPECT_EQ(TrunkRuns(wide, long_gap, ScanAxis::kRows)[0].last, 1);
}

TEST(RunEdgePx, AMixedPixelBeyondTheEndHoldsTheSilhouette) {
  // One row: stem at 2 m on pixels 2-5, background at 4 m from pixel 7; pixel 6 between.
  const int w = 10;
  OrganisedCloud cloud;
  cloud.width_px = w;
  cloud.height_px = 1;
  cloud.points_in_camera.assign(w, Eigen::Vector3f(0.0f, 0.0f, 4.0f));
  std::vector<uint8_t> trunk(w, 0);
  for (int u = 2; u <= 5; ++u) {
    cloud.points_in_camera[u].z() = 2.0f;
    trunk[u] = 1;
  }
  const ScanGrid grid{ScanAxis::kRows, w, 1};
  cloud.points_in_camera[6].z() = 3.0f;  // mixed: the silhouette is inside pixel 6
  EXPECT_DOUBLE_EQ(RunEdgePx(cloud, trunk, grid, 0, 5, +1), 6.0);
  EXPECT_DOUBLE_EQ(RunEdgePx(cloud, trunk, grid, 0, 2, -1), 1.5);  // pixel 1 is background
  cloud.points_in_camera[6].z() = 3.95f;  // at the background's depth: a plain edge
  EXPECT_DOUBLE_EQ(RunEdgePx(cloud, trunk, grid, 0, 5, +1), 5.5);
  cloud.points_in_camera[6].z() = 2.02f;  // at the stem's depth, only not in the mask
  EXPECT_DOUBLE_EQ(RunEdgePx(cloud, trunk, grid, 0, 5, +1), 5.5);
  // Two mixed pixels (the stem's last, left out of the run, and the background's first): the
  // silhouette lies between them.
  cloud.points_in_camera[6].z() = 3.0f;
  cloud.points_in_camera[7].z() = 3.5f;
  EXPECT_DOUBLE_EQ(RunEdgePx(cloud, trunk, grid, 0, 5, +1), 6.5);
  // The second at the background's depth: one mixed pixel.
  cloud.points_in_camera[7].z() = 3.97f;
  EXPECT_DOUBLE_EQ(RunEdgePx(cloud, trunk, grid, 0, 5, +1), 6.0);
  cloud.points_in_camera[7].z() = 4.0f;
  // Nothing behind within two pixels (no depth there): no way to tell, a plain edge.
  cloud.points_in_camera[6].z() = 3.0f;
  for (int u : {7, 8})
    cloud.points_in_camera[u] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  EXPECT_DOUBLE_EQ(RunEdgePx(cloud, trunk, grid, 0, 5, +1), 5.5);
  EXPECT_DOUBLE_EQ(RunEdgePx(cloud, trunk, grid, 0, 9, +1), 9.5);  // at the image border
}

}  // namespace
}  // namespace forsense3d
