#include "forsense3d/synth/scene.hpp"

#include <gtest/gtest.h>

#include <string>

namespace forsense3d::synth {
namespace {

std::string ErrorOf(const std::string& json) {
  try {
    ParseSceneJson(json);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ParseSceneJson, ReadsEveryPartAndKeepsDefaultsForTheRest) {
  const Scene s = ParseSceneJson(R"({
    "name": "t", "seed": 42, "depth_scale_m": 0.0005,
    "stems": [{"tree_id": 4, "position_m": [1, 2], "dbh_m": 0.4, "lean_deg": 5,
               "bark": {"amplitude_m": 0.003}, "flare": {"amplitude": 0.2},
               "sweeps": [{"shape": "curve", "amplitude_m": 0.05, "azimuth_deg": 90}],
               "stubs": [{"height_m": 2.0, "length_m": 0.1}]}],
    "ground": {"slope_deg": 5, "roughness_m": 0.02},
    "clutter": {"undergrowth_blobs": 3},
    "blobs": [{"centre_m": [0, 1, 0.2], "radius_m": 0.1}],
    "walls": [{"point_m": [0, 5, 0], "normal": [0, -1, 0]}],
    "camera": {"sensor": "iphone-lidar", "portrait": true, "distance_m": 1.2, "pitch_deg": 10},
    "walk": {"num_frames": 5, "speed_m_s": 1.0},
    "noise": {"model": "none"}})");
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.seed, 42u);
  EXPECT_DOUBLE_EQ(s.depth_scale_m, 0.0005);
  ASSERT_EQ(s.stems.size(), 1u);
  const StemSpec& st = s.stems[0];
  EXPECT_EQ(st.tree_id, 4);
  EXPECT_DOUBLE_EQ(st.position_m.y(), 2.0);
  EXPECT_DOUBLE_EQ(st.dbh_m, 0.4);
  EXPECT_DOUBLE_EQ(st.taper_cm_per_m, StemSpec{}.taper_cm_per_m);  // default kept
  EXPECT_DOUBLE_EQ(st.bark.amplitude_m, 0.003);
  EXPECT_EQ(st.bark.ridges, BarkSpec{}.ridges);
  ASSERT_EQ(st.sweeps.size(), 1u);
  EXPECT_EQ(st.sweeps[0].shape, SweepSpec::Shape::kCurve);
  ASSERT_EQ(st.stubs.size(), 1u);
  EXPECT_DOUBLE_EQ(st.stubs[0].length_m, 0.1);
  EXPECT_DOUBLE_EQ(s.ground.slope_deg, 5.0);
  EXPECT_EQ(s.clutter.undergrowth_blobs, 3);
  ASSERT_EQ(s.blobs.size(), 1u);
  ASSERT_EQ(s.walls.size(), 1u);
  EXPECT_EQ(s.camera.sensor, "iphone-lidar");
  EXPECT_TRUE(s.camera.portrait);
  EXPECT_FALSE(s.camera.position_m.has_value());
  EXPECT_EQ(s.walk.num_frames, 5);
  EXPECT_EQ(s.noise.model, NoiseSpec::Model::kNone);
}

TEST(ParseSceneJson, UnknownKeysAreErrorsWithTheirPath) {
  EXPECT_NE(ErrorOf(R"({"stems": [{"dbh": 0.3}]})").find("stems[0].dbh"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"stems": [{}], "camera": {"distanse_m": 2}})").find("camera.distanse_m"),
            std::string::npos);
}

TEST(ParseSceneJson, WrongTypesAndBadValuesAreErrors) {
  EXPECT_NE(ErrorOf(R"({"stems": [{"dbh_m": "big"}]})").find("must be a number"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"stems": [{"dbh_m": -1}]})").find("dbh_m"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"stems": [{}], "camera": {"sensor": "kinect"}})").find("unknown sensor"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"stems": [{}, {}]})").find("tree_id is used twice"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"stems": []})").find("at least one stem"), std::string::npos);
  EXPECT_NE(ErrorOf("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"stems": [{}], "noise": {"model": "loud"}})").find("noise.model"),
            std::string::npos);
}

TEST(SceneCheck, AcceptsTheDefaultsWithOneStem) {
  Scene s;
  s.stems.push_back({});
  EXPECT_NO_THROW(s.Check());
  s.walk.fps = 0.0;
  EXPECT_THROW(s.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d::synth
