#include "forsense3d/eval/survey_score.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../test_util.hpp"

namespace forsense3d {
namespace {

using testing::PlacedTree;

TEST(SurveyScore, ScoreAgainstTruthCountsMatchesExtrasAndOrder) {
  CaptureTruth truth;
  for (int k = 0; k < 4; ++k) {
    TreeTruth t;
    t.tree_id = std::to_string(k + 1);
    t.dbh_cm = 30.0;
    t.tape_cm = {NAN, 30.2, NAN};
    t.dbh_centre_m = {3.0 * k, 0.0, 1.4};
    t.row = 1;
    truth.trees.push_back(t);
  }
  for (int f = 0; f < 3; ++f) truth.frames.push_back({"f", {"1", "2", "3", "4"}, {}, {}});
  std::vector<TreeRow> trees = {PlacedTree("1", 0.05, 0, 30.5),
                                PlacedTree("2", 3.0, 0.1, 29.5),
                                PlacedTree("3", 3.1, 0.0, 29.0),
                                PlacedTree("4", 9.0, 0.0, 30.0),
                                PlacedTree("5", 20.0, 0.0, 30.0)};
  trees[0].outline_cm[1] = 30.3;
  const SurveyScore s = ScoreSurvey(truth, trees);
  EXPECT_EQ(s.truth_trees, 4);
  EXPECT_EQ(s.measured, 5);
  EXPECT_EQ(s.matched, 3);
  EXPECT_EQ(s.missed, 1);
  EXPECT_EQ(s.duplicates, 1);
  EXPECT_EQ(s.extra, 1);
  EXPECT_TRUE(s.in_order);
  EXPECT_NEAR(s.dbh_mae_cm, (0.5 + 0.5 + 0.0) / 3, 1e-9);
  EXPECT_EQ(s.n_outline, 1);
  EXPECT_NEAR(s.outline_tape_mae_cm, 0.1, 1e-9);
  EXPECT_NEAR(s.median_tape_mae_cm, 0.3, 1e-9);
  EXPECT_NEAR(s.position_max_m, 0.1, 1e-9);
  std::swap(trees[0], trees[3]);
  EXPECT_FALSE(ScoreSurvey(truth, trees).in_order);
}

TEST(SurveyScore, ALongSurveyOnABentPathIsScoredRunByRun) {
  // 32 true trees 3 m apart along x. The survey's positions: the first 16 shifted by
  // (0.4, 0.3) m and the rest turned by 4 degrees about the 17th and shifted alike (a path
  // bent by the heading's drift: the last tree 3 m off). One rigid motion cannot place both halves;
  // one per run of 16 places every tree.
  CaptureTruth truth;
  std::vector<TreeRow> trees;
  const double a = 4.0 * M_PI / 180.0;
  for (int k = 0; k < 32; ++k) {
    TreeTruth t;
    t.tree_id = std::to_string(k + 1);
    t.dbh_centre_m = {3.0 * k, 0.0, 1.4};
    truth.trees.push_back(t);
    const double x = 3.0 * k, y = 0.0;
    if (k < 16) {
      trees.push_back(PlacedTree(t.tree_id, x + 0.4, y + 0.3, 30.0));
    } else {
      const double u = x - 48.0;
      trees.push_back(PlacedTree(
          t.tree_id, 48.0 + std::cos(a) * u - std::sin(a) * y + 0.4, std::sin(a) * u + 0.3, 30.0));
    }
  }
  for (int f = 0; f < 3; ++f) {
    FrameTruth ft;
    for (const TreeTruth& t : truth.trees) ft.tree_ids.push_back(t.tree_id);
    truth.frames.push_back(ft);
  }
  const SurveyScore piecewise = ScoreSurveyPiecewise(truth, trees, CameraPoseInWorld{});
  EXPECT_EQ(piecewise.truth_trees, 32);
  EXPECT_EQ(piecewise.measured, 32);
  EXPECT_EQ(piecewise.matched, 32);
  EXPECT_EQ(piecewise.missed, 0);
  EXPECT_EQ(piecewise.duplicates, 0);
  EXPECT_EQ(piecewise.extra, 0);
  EXPECT_LT(piecewise.position_max_m, 0.01);
  const SurveyScore whole =
      ScoreSurvey(truth, trees, 0.5, AlignSurveyToTruth(trees, truth, CameraPoseInWorld{}));
  EXPECT_LT(whole.matched, 28);
}

}  // namespace
}  // namespace forsense3d
