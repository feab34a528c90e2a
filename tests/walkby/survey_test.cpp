#include "forsense3d/walkby/survey.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

#include "../test_util.hpp"
#include "forsense3d/core/random.hpp"

namespace forsense3d {
namespace {

using testing::PlacedTree;

/// Two rows 3 m apart along +x, 2.5 m spacing; the first row lacks its 4th and 5th trees.
std::vector<TreeRow> TwoRows() {
  std::vector<TreeRow> trees;
  int id = 1;
  for (int k = 0; k < 8; ++k)
    if (k != 3 && k != 4)
      trees.push_back(PlacedTree(std::to_string(id++), 2.5 * k, 0.05 * (k % 2), 30.0));
  for (int k = 0; k < 8; ++k)
    trees.push_back(PlacedTree(std::to_string(id++), 1.25 + 2.5 * k, 3.0, 20.0));
  return trees;
}

TEST(Survey, RowsSpacingGapsAndPlotStatistics) {
  std::vector<TreeRow> trees = TwoRows();
  TreeRow unplaced;  // a tree without a position takes no part
  unplaced.tree_id = "99";
  trees.push_back(unplaced);
  SurveyParams p;
  p.area_ha = 0.01;
  const SurveyStats s = ComputeSurveyStats(trees, Eigen::Vector3d::UnitZ(), p);
  EXPECT_EQ(s.stems, 14);
  ASSERT_EQ(s.planted_rows.size(), 2u);
  EXPECT_EQ(s.planted_rows[0].stems, 6);
  EXPECT_EQ(s.planted_rows[1].stems, 8);
  EXPECT_NEAR(s.planted_rows[0].spacing_m, 2.5, 0.01);
  EXPECT_NEAR(s.planted_rows[1].spacing_m, 2.5, 0.01);
  ASSERT_EQ(s.planted_rows[0].gaps_m.size(), 2u);
  EXPECT_NEAR(s.planted_rows[0].gaps_m[0][0], 7.5, 0.01);
  EXPECT_NEAR(s.planted_rows[0].gaps_m[1][0], 10.0, 0.01);
  EXPECT_TRUE(s.planted_rows[1].gaps_m.empty());
  EXPECT_EQ(trees[0].planted_row, 1);
  EXPECT_EQ(trees[6].planted_row, 2);
  EXPECT_EQ(trees.back().planted_row, 0);
  // 6 stems of 30 cm and 8 of 20 cm.
  const double ba = 6 * M_PI / 4 * 0.09 + 8 * M_PI / 4 * 0.04;
  EXPECT_NEAR(s.basal_area_m2, ba, 1e-9);
  EXPECT_NEAR(s.basal_area_m2_per_ha, ba / 0.01, 1e-6);
  EXPECT_NEAR(s.stems_per_ha, 1400.0, 1e-9);
  EXPECT_NEAR(s.qmd_cm, std::sqrt((6 * 900.0 + 8 * 400.0) / 14), 1e-9);
  // Each row's own.
  EXPECT_EQ(s.planted_rows[0].stems_with_dbh, 6);
  EXPECT_NEAR(s.planted_rows[0].basal_area_m2, 6 * M_PI / 4 * 0.09, 1e-9);
  EXPECT_NEAR(s.planted_rows[0].qmd_cm, 30.0, 1e-9);
  EXPECT_NEAR(s.planted_rows[1].basal_area_m2, 8 * M_PI / 4 * 0.04, 1e-9);
  EXPECT_NEAR(s.planted_rows[1].qmd_cm, 20.0, 1e-9);
}

TEST(Survey, TheOutlineReadingIsTheTreesDbhWhereThereIsOne) {
  std::vector<TreeRow> trees = {PlacedTree("1", 0, 0, 30.0), PlacedTree("2", 3, 0, 30.0)};
  trees[1].outline_cm[1] = 40.0;
  const SurveyStats s = ComputeSurveyStats(trees, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(s.qmd_cm, std::sqrt((900.0 + 1600.0) / 2), 1e-9);
  EXPECT_TRUE(std::isnan(s.stems_per_ha));  // no area given
}

TEST(Survey, AYUpFrameSuchAsArkitsIsHandled) {
  // The same row in a frame whose vertical is +y: positions (x, 1.4, z).
  std::vector<TreeRow> trees;
  for (int k = 0; k < 6; ++k) {
    if (k == 2) continue;
    TreeRow t = PlacedTree(std::to_string(k), 3.0 * k, 0.0, 25.0);
    t.position_m = {3.0 * k, 1.4, -2.0};
    trees.push_back(t);
  }
  const SurveyStats s = ComputeSurveyStats(trees, Eigen::Vector3d::UnitY());
  ASSERT_EQ(s.planted_rows.size(), 1u);
  ASSERT_EQ(s.planted_rows[0].gaps_m.size(), 1u);
  EXPECT_NEAR(s.planted_rows[0].gaps_m[0][0], 6.0, 1e-6);
  EXPECT_NEAR(s.planted_rows[0].gaps_m[0][1], 1.4, 1e-6);
  EXPECT_NEAR(s.planted_rows[0].gaps_m[0][2], -2.0, 1e-6);
}

TEST(Survey, LatitudeAndLongitudeFromTheOriginAndHeading) {
  // Heading 90: the x axis points east, y north... no: y is 90 degrees anticlockwise of x,
  // i.e. north when x points east.
  std::vector<TreeRow> trees = {PlacedTree("1", 100.0, 0.0, 30), PlacedTree("2", 0.0, 100.0, 30)};
  GeoReferenceTrees(trees, Eigen::Vector3d::UnitZ(), GeoReference{-37.5, 145.0, 90.0});
  const double m_per_deg_lat = 6371008.8 * M_PI / 180.0;
  EXPECT_NEAR(trees[0].latitude_deg, -37.5, 1e-9);
  EXPECT_NEAR(
      (trees[0].longitude_deg - 145.0) * m_per_deg_lat * std::cos(-37.5 * M_PI / 180), 100.0, 1e-6);
  EXPECT_NEAR((trees[1].latitude_deg + 37.5) * m_per_deg_lat, 100.0, 1e-6);
  EXPECT_NEAR(trees[1].longitude_deg, 145.0, 1e-9);
  EXPECT_THROW(GeoReferenceTrees(trees, Eigen::Vector3d::UnitZ(), GeoReference{95.0, 0.0, 0.0}),
               std::invalid_argument);
}

TEST(Survey, TagsInWalkingOrderOrByPosition) {
  std::vector<TreeRow> trees = {
      PlacedTree("1", 0, 0, 30), PlacedTree("2", 3, 0, 30), PlacedTree("3", 6, 0, 30)};
  EXPECT_TRUE(ApplyTags(trees, "A-1\nA-2\r\nA-3\n").empty());
  EXPECT_EQ(trees[1].tag, "A-2");
  EXPECT_EQ(trees[2].tag, "A-3");
  // Two tags for three trees: said, and the last tree keeps none.
  for (TreeRow& t : trees) t.tag.clear();
  const std::vector<std::string> w = ApplyTags(trees, "tag\nB-1\nB-2\n");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("2 tags for 3 trees"), std::string::npos) << w[0];
  EXPECT_EQ(trees[0].tag, "B-1");
  EXPECT_TRUE(trees[2].tag.empty());
  // By position: each tree takes the nearest tag within a metre.
  for (TreeRow& t : trees) t.tag.clear();
  const std::vector<std::string> w2 =
      ApplyTags(trees, "x_m,y_m,tag\n6.2,0.1,C-3\n0.1,-0.2,C-1\n20,0,C-far\n");
  EXPECT_EQ(trees[0].tag, "C-1");
  EXPECT_TRUE(trees[1].tag.empty());
  EXPECT_EQ(trees[2].tag, "C-3");
  ASSERT_EQ(w2.size(), 1u);
  EXPECT_NE(w2[0].find("tree 2 has no tag"), std::string::npos) << w2[0];
  EXPECT_FALSE(ApplyTags(trees, "").empty());
}

}  // namespace
}  // namespace forsense3d

namespace forsense3d {
namespace {

TEST(Survey, AGpsTrackPlacesTheCamerasPathOnTheEarth) {
  // The camera walks 30 m along its frame's x axis; the frame's x points north-east (45
  // degrees) from an origin at 45 S, 170 E. Fixes every 2 s with 1 m of seeded noise in each
  // of east and north: the fitted heading within 5 degrees (its standard error is about 1.6)
  // and the trees placed within 1.5 m.
  const GeoReference truth{-45.0, 170.0, 45.0};
  std::vector<std::pair<double, Eigen::Vector3d>> camera;
  for (int i = 0; i <= 300; ++i) camera.emplace_back(0.1 * i, Eigen::Vector3d(0.1 * i, -2.0, 1.4));
  std::vector<TreeRow> at_fixes;  // the camera's positions at the fixes, as trees
  for (int k = 0; k <= 15; ++k) {
    TreeRow t = PlacedTree(std::to_string(k), 2.0 * k, -2.0, 0.0);
    t.position_m[2] = 1.4;
    at_fixes.push_back(t);
  }
  GeoReferenceTrees(at_fixes, Eigen::Vector3d::UnitZ(), truth);
  Random rng(7);
  std::vector<GpsFix> track;
  constexpr double kMetresPerDeg = 6371008.8 * M_PI / 180.0;
  for (size_t k = 0; k < at_fixes.size(); ++k)
    track.push_back(
        GpsFix{2.0 * static_cast<double>(k),
               at_fixes[k].latitude_deg + rng.Normal(0.0, 1.0) / kMetresPerDeg,
               at_fixes[k].longitude_deg +
                   rng.Normal(0.0, 1.0) / (kMetresPerDeg * std::cos(-45.0 * M_PI / 180.0))});
  track.push_back(GpsFix{500.0, 0.0, 0.0});  // after the recording: left out
  std::string why;
  const std::optional<GpsFit> fit =
      FitGeoReferenceToGps(track, camera, Eigen::Vector3d::UnitZ(), &why);
  ASSERT_TRUE(fit) << why;
  EXPECT_EQ(fit->fixes_used, 16);
  EXPECT_NEAR(fit->geo.heading_deg, 45.0, 5.0);
  EXPECT_GT(fit->rms_m, 0.7);
  EXPECT_LT(fit->rms_m, 2.5);
  std::vector<TreeRow> trees = {PlacedTree("a", 5.0, 3.0, 30.0), PlacedTree("b", 25.0, 3.0, 30.0)};
  std::vector<TreeRow> expected = trees;
  GeoReferenceTrees(trees, Eigen::Vector3d::UnitZ(), fit->geo);
  GeoReferenceTrees(expected, Eigen::Vector3d::UnitZ(), truth);
  for (size_t k = 0; k < trees.size(); ++k) {
    EXPECT_NEAR(trees[k].latitude_deg, expected[k].latitude_deg, 1.5 / kMetresPerDeg) << k;
    EXPECT_NEAR(trees[k].longitude_deg,
                expected[k].longitude_deg,
                1.5 / (kMetresPerDeg * std::cos(-45.0 * M_PI / 180.0)))
        << k;
  }
  // Too few fixes within the recording, or all at one spot: no fit, and why.
  EXPECT_FALSE(FitGeoReferenceToGps({track.back()}, camera, Eigen::Vector3d::UnitZ(), &why));
  EXPECT_NE(why.find("3 or more"), std::string::npos);
  std::vector<GpsFix> still(5, track.front());
  for (int k = 0; k < 5; ++k) still[k].timestamp_s = 0.2 * k;
  EXPECT_FALSE(FitGeoReferenceToGps(still, camera, Eigen::Vector3d::UnitZ(), &why));
  EXPECT_NE(why.find("5 m"), std::string::npos);
}

TEST(Survey, ARigidMotionOfThePlaneIsFittedToItsPairs) {
  const Rigid2d truth{0.4, Eigen::Vector2d(3.0, -1.0)};
  std::vector<Eigen::Vector2d> from = {{0, 0}, {2, 0}, {0, 3}, {5, 4}}, to;
  for (const Eigen::Vector2d& p : from) to.push_back(truth.Apply(p));
  const Rigid2d fit = FitRigid2d(from, to);
  EXPECT_NEAR(fit.angle_rad, 0.4, 1e-12);
  EXPECT_NEAR((fit.shift_m - truth.shift_m).norm(), 0.0, 1e-12);
  EXPECT_NEAR(fit.rms_m, 0.0, 1e-12);
  to[3].x() += 1.0;  // one pair off: a residual
  EXPECT_GT(FitRigid2d(from, to).rms_m, 0.1);
}

TEST(Survey, AGpsTrackIsReadFromItsCsvAndABadLineIsNamed) {
  const std::vector<GpsFix> t = ParseGpsTrack(
      "timestamp_s,latitude_deg,longitude_deg,accuracy_m\n10.0,-37.5,145.25,3\n\n11.5, -37.50001 "
      ",145.2501,4\n");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t[1].timestamp_s, 11.5);
  EXPECT_DOUBLE_EQ(t[1].latitude_deg, -37.50001);
  try {
    ParseGpsTrack("timestamp_s,latitude_deg,longitude_deg\n1,2,3\n2,north,3\n");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("record 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseGpsTrack("time,lat,lon\n1,2,3\n"), std::invalid_argument);
  EXPECT_THROW(ParseGpsTrack(""), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
