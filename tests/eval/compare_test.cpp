#include "forsense3d/eval/compare.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../hand_made_comparison.hpp"

namespace forsense3d {
namespace {

using testing::HandMade;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(CompareWithTruth, MatchesBinsAndAggregates) {
  const Comparison c = CompareWithTruth({HandMade()});
  const AccuracyRow* all3 =
      c.Find(Level::kFrame, Method::k3d, Quantity::kDbh, BinGroup::kAll, "all");
  ASSERT_NE(all3, nullptr);
  EXPECT_EQ(all3->n_expected, 3);  // three frames have a truth ...
  EXPECT_EQ(all3->stats.n, 2);     // ... two were measured
  EXPECT_DOUBLE_EQ(all3->stats.mae, 0.5);
  EXPECT_DOUBLE_EQ(all3->stats.bias, 0.0);
  // Distance bins from truth.json, tilt bins from the frames' gravity.
  const AccuracyRow* near2 =
      c.Find(Level::kFrame, Method::k2d, Quantity::kDbh, BinGroup::kDistance, "1-2 m");
  ASSERT_NE(near2, nullptr);
  EXPECT_EQ(near2->stats.n, 2);
  EXPECT_DOUBLE_EQ(near2->stats.mae, 1.5);
  const AccuracyRow* tilted2 =
      c.Find(Level::kFrame, Method::k2d, Quantity::kDbh, BinGroup::kTilt, "10-15 deg");
  ASSERT_NE(tilted2, nullptr);
  EXPECT_DOUBLE_EQ(tilted2->stats.mae, 5.0);
  ASSERT_NE(c.Find(Level::kFrame, Method::k2d, Quantity::kDbh, BinGroup::kCamera, "64x48"),
            nullptr);
  // No truth at 0.3 m: no rows for it.
  EXPECT_EQ(c.Find(Level::kFrame, Method::k2d, Quantity::kD030, BinGroup::kAll, "all"), nullptr);
  // Tree level.
  const AccuracyRow* tree2 =
      c.Find(Level::kTree, Method::k2d, Quantity::kDbh, BinGroup::kAll, "all");
  ASSERT_NE(tree2, nullptr);
  EXPECT_DOUBLE_EQ(tree2->stats.bias, 2.5);
  const AccuracyRow* st =
      c.Find(Level::kFrame, Method::k2d, Quantity::kStraightness, BinGroup::kAll, "all");
  ASSERT_NE(st, nullptr);
  EXPECT_NEAR(st->stats.mae, (0.05 + 0.05 + 0.4) / 3.0, 1e-12);
  // Repeatability of the 3d DBH: values 30.5 and 29.5.
  int found = 0;
  for (const RepeatabilityRow& r : c.repeatability)
    if (r.method == Method::k3d && r.quantity == Quantity::kDbh) {
      ++found;
      EXPECT_EQ(r.n_trees, 1);
      EXPECT_NEAR(r.mean_sd, std::sqrt(0.5), 1e-12);
      EXPECT_NEAR(r.mean_pair_difference, 1.0, 1e-12);
    }
  EXPECT_EQ(found, 1);
  // The baseline's rows come first.
  ASSERT_FALSE(c.accuracy.empty());
  EXPECT_EQ(c.accuracy.front().method, Method::k2d);
}

TEST(CompareWithTruth, FrameMatchesTheTreeWithMostPixels) {
  CaptureForComparison c = HandMade();
  TreeTruth other;
  other.tree_id = "9";
  other.dbh_cm = 50.0;
  c.truth.trees.push_back(other);
  c.truth.frames[1].tree_ids = {"4", "9"};
  c.truth.frames[1].stem_pixels = {100, 900};
  c.truth.frames[1].distances_m = {1.5, 2.5};
  const Comparison cmp = CompareWithTruth({c});
  int matched = 0;
  for (const MatchedValue& v : cmp.frame_values)
    if (v.frame == "f1" && v.quantity == Quantity::kDbh) {
      ++matched;
      EXPECT_EQ(v.tree_id, "9");
      EXPECT_DOUBLE_EQ(v.truth, 50.0);
      EXPECT_DOUBLE_EQ(v.distance_m, 2.5);
    }
  EXPECT_EQ(matched, 2);  // both methods' rows of frame f1
  // The capture's tree is still tree 4 (most pixels overall).
  ASSERT_FALSE(cmp.tree_values.empty());
  for (const MatchedValue& v : cmp.tree_values) EXPECT_EQ(v.tree_id, "4");
}

TEST(CompareWithTruth, TreesTaggedWithTextMatchToo) {
  CaptureForComparison c = HandMade();
  c.truth.trees[0].tree_id = "A-17";
  for (FrameTruth& f : c.truth.frames) f.tree_ids = {"A-17"};
  const Comparison cmp = CompareWithTruth({c});
  ASSERT_EQ(cmp.frame_values.size(), CompareWithTruth({HandMade()}).frame_values.size());
  for (const MatchedValue& v : cmp.frame_values) EXPECT_EQ(v.tree_id, "A-17");
}

TEST(CompareWithTruth, NothingToMatchGivesNoRows) {
  CaptureForComparison c = HandMade();
  c.truth.trees.clear();  // a truth file that names no tree
  const Comparison cmp = CompareWithTruth({c});
  EXPECT_TRUE(cmp.frame_values.empty());
  EXPECT_TRUE(cmp.tree_values.empty());
  EXPECT_TRUE(cmp.accuracy.empty());
  // A truth without the quantity measured: no row for it, the others stay.
  CaptureForComparison d = HandMade();
  d.truth.trees[0].straightness_3d = kNan;
  const Comparison only_dbh = CompareWithTruth({d});
  EXPECT_EQ(
      only_dbh.Find(Level::kFrame, Method::k2d, Quantity::kStraightness, BinGroup::kAll, "all"),
      nullptr);
  EXPECT_NE(only_dbh.Find(Level::kFrame, Method::k2d, Quantity::kDbh, BinGroup::kAll, "all"),
            nullptr);
}

TEST(MatchedValue, BinsByGroup) {
  MatchedValue v;
  v.distance_m = 2.4;
  v.tilt_deg = 12.0;
  v.camera = "848x480";
  EXPECT_EQ(v.Bin(BinGroup::kAll), "all");
  EXPECT_EQ(v.Bin(BinGroup::kDistance), "2-3 m");
  EXPECT_EQ(v.Bin(BinGroup::kTilt), "10-15 deg");
  EXPECT_EQ(v.Bin(BinGroup::kCamera), "848x480");
  EXPECT_STREQ(ToString(Level::kTree), "tree");
  EXPECT_STREQ(ToString(BinGroup::kDistance), "distance");
}

}  // namespace
}  // namespace forsense3d
