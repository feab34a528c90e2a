#include "forsense3d/synth/walkby.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forsense3d/synth/generate.hpp"

namespace forsense3d::synth {
namespace {

TEST(Walkby, RowsOfStemsNumberedInWalkingOrderWithTheirGaps) {
  WalkbyParams p;
  p.rows = 2;
  p.positions_per_row = 12;
  p.gap_fraction = 0.2;
  p.seed = 5;
  const Scene s = WalkbyScene(p);
  ASSERT_FALSE(s.stems.empty());
  EXPECT_EQ(s.stems.size() + s.gaps.size(), 24u);
  EXPECT_FALSE(s.gaps.empty());
  double last_x = -1e9;
  for (size_t i = 0; i < s.stems.size(); ++i) {
    const StemSpec& st = s.stems[i];
    EXPECT_EQ(st.tree_id, static_cast<int>(i) + 1);
    EXPECT_GE(st.position_m.x(), last_x);
    last_x = st.position_m.x();
    EXPECT_TRUE(st.row == 1 || st.row == 2);
    EXPECT_NEAR(st.position_m.y(), (st.row - 1) * p.row_spacing_m, 0.5);
    EXPECT_LE(2.0 * st.ellipticity, p.max_ovality + 1e-12);
    EXPECT_GE(st.dbh_m, 0.10);
    EXPECT_LE(st.dbh_m, 0.48);
  }
  // Neighbours in a row stand 2-4 m apart, or twice that across a gap.
  for (int row = 1; row <= 2; ++row) {
    std::vector<double> xs;
    for (const StemSpec& st : s.stems)
      if (st.row == row) xs.push_back(st.position_m.x());
    for (size_t i = 1; i < xs.size(); ++i) {
      EXPECT_GT(xs[i] - xs[i - 1], 2.0 - 0.5);
      EXPECT_LT(xs[i] - xs[i - 1], 3 * 4.0 + 0.5);
    }
  }
  // The surveyor walks along y = -distance past every stem, looking across the rows.
  ASSERT_TRUE(s.camera.position_m.has_value());
  EXPECT_GE(-s.camera.position_m->y(), p.min_distance_m);
  EXPECT_LE(-s.camera.position_m->y(), p.max_distance_m);
  const double x_end = s.camera.position_m->x() + s.walk.speed_m_s * s.walk.num_frames / s.walk.fps;
  EXPECT_LT(s.camera.position_m->x(), s.stems.front().position_m.x());
  EXPECT_GT(x_end, s.stems.back().position_m.x());
  EXPECT_NEAR(s.camera.yaw_deg, 90.0, 8.0);
  EXPECT_FALSE(s.blobs.empty());  // bushes
  // The same parameters give the same scene; the scene survives its JSON.
  EXPECT_EQ(SceneToJson(WalkbyScene(p)), SceneToJson(s));
  EXPECT_EQ(SceneToJson(ParseSceneJson(SceneToJson(s))), SceneToJson(s));
}

TEST(Walkby, TruthGivesEachTreesRowCentreAndTheGaps) {
  WalkbyParams p;
  p.positions_per_row = 4;
  p.gap_fraction = 0.0;
  const Scene s = WalkbyScene(p);
  const CaptureSynthesizer synth(s);
  const std::vector<TreeTruth> trees = synth.TreeTruths();
  ASSERT_EQ(trees.size(), 4u);
  for (size_t i = 0; i < trees.size(); ++i) {
    EXPECT_EQ(trees[i].row, 1);
    EXPECT_NEAR(trees[i].dbh_centre_m[0], s.stems[i].position_m.x(), 0.1);  // lean <= 3 deg
    EXPECT_NEAR(trees[i].dbh_centre_m[2] - trees[i].base_z_m, 1.4, 0.01);
  }
}

TEST(Walkby, BadParametersAreNamed) {
  WalkbyParams p;
  p.rows = 3;
  EXPECT_THROW(WalkbyScene(p), std::invalid_argument);
  p = {};
  p.sensor = "no-such-camera";
  EXPECT_THROW(WalkbyScene(p), std::invalid_argument);
  p = {};
  p.max_spacing_m = 1.5;
  EXPECT_THROW(WalkbyScene(p), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d::synth
