#include "forsense3d/io/truth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "../test_util.hpp"
#include "forsense3d/io/atomic_write.hpp"
#include "forsense3d/io/capture.hpp"

namespace forsense3d {
namespace {

TEST(Truth, RoundTripsThroughJson) {
  CaptureTruth t;
  t.generator = "test";
  t.trees.push_back({"7", 31.2, 30.0, 28.1, 0.987, 3.5, 1.0, 2.0, 0.1});
  t.frames.push_back({"000001", {"7", "9"}, {1200, 30}, {2.5, 6.25}, 1.41});
  testing::TempDir tmp;
  WriteFileAtomic(tmp / "truth.json", TruthToJson(t));
  const CaptureTruth r = ReadTruth(tmp / "truth.json");
  EXPECT_EQ(r.generator, "test");
  ASSERT_EQ(r.trees.size(), 1u);
  EXPECT_EQ(r.trees[0].tree_id, "7");
  EXPECT_NEAR(r.trees[0].d030_cm, 31.2, 1e-9);
  EXPECT_NEAR(r.trees[0].dbh_cm, 30.0, 1e-9);
  EXPECT_NEAR(r.trees[0].d270_cm, 28.1, 1e-9);
  EXPECT_NEAR(r.trees[0].straightness_3d, 0.987, 1e-9);
  EXPECT_NEAR(r.trees[0].lean_deg, 3.5, 1e-9);
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.frames[0].tree_ids, (std::vector<TreeId>{"7", "9"}));
  EXPECT_EQ(r.frames[0].stem_pixels, (std::vector<int>{1200, 30}));
  EXPECT_EQ(r.frames[0].distances_m, (std::vector<double>{2.5, 6.25}));
  EXPECT_DOUBLE_EQ(r.frames[0].camera_height_m, 1.41);
  ASSERT_NE(r.FindTree("7"), nullptr);
  EXPECT_EQ(r.FindTree("8"), nullptr);
  // The optional form fields are absent until given, then round-trip.
  EXPECT_TRUE(std::isnan(r.trees[0].max_sagitta_cm));
  EXPECT_TRUE(r.frames[0].sweep_azimuth_deg.empty());
  EXPECT_TRUE(std::isnan(r.trees[0].tape_cm[1]));
  t.trees[0].max_sagitta_cm = 2.5;
  t.trees[0].tape_cm = {33.0, 30.4, NAN};
  t.frames[0].sweep_azimuth_deg = {10.0, NAN};
  t.frames[0].lean_azimuth_deg = {200.0, 30.0};
  t.frames[0].stem_span_m = {std::array<double, 2>{0.0, 3.1}, std::array<double, 2>{1.0, 2.0}};
  EXPECT_EQ(r.trees[0].row, 0);
  EXPECT_TRUE(std::isnan(r.trees[0].dbh_centre_m[0]));
  EXPECT_TRUE(r.gaps.empty());
  EXPECT_EQ(r.trees[0].fork_group, 0);
  t.trees[0].row = 2;
  t.trees[0].fork_group = 3;
  t.trees[0].fork_height_m = 0.65;
  t.trees[0].dbh_centre_m = {1.5, -0.25, 1.42};
  t.gaps = {GapTruth{2, 4.5, 3.0}};
  WriteFileAtomic(tmp / "form.json", TruthToJson(t));
  const CaptureTruth f = ReadTruth(tmp / "form.json");
  EXPECT_DOUBLE_EQ(f.trees[0].max_sagitta_cm, 2.5);
  EXPECT_DOUBLE_EQ(f.trees[0].tape_cm[0], 33.0);
  EXPECT_DOUBLE_EQ(f.trees[0].tape_cm[1], 30.4);
  EXPECT_TRUE(std::isnan(f.trees[0].tape_cm[2]));
  EXPECT_EQ(f.trees[0].row, 2);
  EXPECT_EQ(f.trees[0].fork_group, 3);
  EXPECT_DOUBLE_EQ(f.trees[0].fork_height_m, 0.65);
  EXPECT_DOUBLE_EQ(f.trees[0].dbh_centre_m[1], -0.25);
  ASSERT_EQ(f.gaps.size(), 1u);
  EXPECT_EQ(f.gaps[0].row, 2);
  EXPECT_DOUBLE_EQ(f.gaps[0].x_m, 4.5);
  EXPECT_DOUBLE_EQ(f.gaps[0].y_m, 3.0);
  ASSERT_EQ(f.frames[0].sweep_azimuth_deg.size(), 2u);
  EXPECT_DOUBLE_EQ(f.frames[0].sweep_azimuth_deg[0], 10.0);
  EXPECT_TRUE(std::isnan(f.frames[0].sweep_azimuth_deg[1]));
  EXPECT_EQ(f.frames[0].lean_azimuth_deg, (std::vector<double>{200.0, 30.0}));
  ASSERT_EQ(f.frames[0].stem_span_m.size(), 2u);
  EXPECT_DOUBLE_EQ(f.frames[0].stem_span_m[0][1], 3.1);
  // Numeric tags stay JSON numbers, as the generator has always written them.
  EXPECT_NE(TruthToJson(t).find("\"tree_id\": 7"), std::string::npos) << TruthToJson(t);
}

TEST(Truth, MissingValuesReadAsNan) {
  testing::TempDir tmp;
  std::ofstream(tmp / "truth.json") << R"({"trees": [{"tree_id": 3, "dbh_cm": 25.0}]})";
  const CaptureTruth r = ReadTruth(tmp / "truth.json");
  ASSERT_EQ(r.trees.size(), 1u);
  EXPECT_DOUBLE_EQ(r.trees[0].dbh_cm, 25.0);
  EXPECT_TRUE(std::isnan(r.trees[0].d030_cm));
  EXPECT_TRUE(std::isnan(r.trees[0].straightness_3d));
}

TEST(Truth, FrameDistancesAndCameraHeightAreOptional) {
  testing::TempDir tmp;
  std::ofstream(tmp / "truth.json")
      << R"({"trees": [{"tree_id": 1}], "frames": [{"frame": "a", "tree_ids": [1]}]})";
  const CaptureTruth r = ReadTruth(tmp / "truth.json");
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_TRUE(r.frames[0].distances_m.empty());
  EXPECT_TRUE(std::isnan(r.frames[0].camera_height_m));
  EXPECT_EQ(TruthToJson(r).find("camera_height_m"), std::string::npos);
}

TEST(Truth, MalformedFileNamesItself) {
  testing::TempDir tmp;
  std::ofstream(tmp / "truth.json") << R"({"trees": [{"dbh_cm": 25.0}]})";
  try {
    ReadTruth(tmp / "truth.json");
    FAIL();
  } catch (const CaptureError& e) {
    EXPECT_EQ(e.file(), tmp / "truth.json");
    EXPECT_NE(std::string(e.what()).find("tree_id"), std::string::npos);
  }
}

TEST(Truth, TreesTaggedWithText) {
  // Foresters tag trees "A-17" or "plot3-042": such ids read, match their frames and write back.
  testing::TempDir tmp;
  std::ofstream(tmp / "truth.json") << R"({"trees": [{"tree_id": "A-17", "dbh_cm": 31.0},
                                                      {"tree_id": 5, "dbh_cm": 20.0}],
                                           "frames": [{"frame": "a", "tree_ids": ["A-17", 5],
                                                       "stem_pixels": [900, 40]}]})";
  const CaptureTruth r = ReadTruth(tmp / "truth.json");
  ASSERT_EQ(r.trees.size(), 2u);
  EXPECT_EQ(r.trees[0].tree_id, "A-17");
  EXPECT_EQ(r.trees[1].tree_id, "5");
  ASSERT_NE(r.FindTree("A-17"), nullptr);
  EXPECT_DOUBLE_EQ(r.FindTree("A-17")->dbh_cm, 31.0);
  EXPECT_EQ(r.frames[0].tree_ids, (std::vector<TreeId>{"A-17", "5"}));
  WriteFileAtomic(tmp / "again.json", TruthToJson(r));
  const CaptureTruth again = ReadTruth(tmp / "again.json");
  EXPECT_EQ(again.trees[0].tree_id, "A-17");
  EXPECT_EQ(again.frames[0].tree_ids, r.frames[0].tree_ids);
}

TEST(Truth, AnIdThatIsNeitherNumberNorTextIsNamed) {
  testing::TempDir tmp;
  std::ofstream(tmp / "truth.json") << R"({"trees": [{"tree_id": 1}, {"tree_id": [2]}]})";
  try {
    ReadTruth(tmp / "truth.json");
    FAIL();
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("tree 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forsense3d
