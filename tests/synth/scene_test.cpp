#include "forsense3d/synth/scene.hpp"

#include <gtest/gtest.h>

#include <string>

#include "forsense3d/synth/presets.hpp"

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

TEST(SceneToJson, EveryFieldSurvivesTheRoundTrip) {
  Scene s;
  s.name = "all-fields";
  s.seed = 123;
  s.depth_scale_m = 0.0005;
  s.render_rgb = true;
  s.camera.sensor = "iphone-lidar";
  StemSpec st;
  st.tree_id = 5;
  st.position_m = {1.5, -2.0};
  st.dbh_m = 0.41;
  st.taper_cm_per_m = 1.7;
  st.height_m = 12.0;
  st.lean_deg = 7.0;
  st.lean_azimuth_deg = 33.0;
  st.ellipticity = 0.04;
  st.ellipse_azimuth_deg = 71.0;
  st.bark = {0.003, 31, 0.5};
  st.flare = {0.3, 0.4, 6, 0.2, 15.0};
  st.sweeps.push_back({SweepSpec::Shape::kCurve, 0.05, 120.0, 0.8, 3.1});
  st.stubs.push_back({2.2, 45.0, 30.0, 0.09, 0.025});
  s.stems.push_back(st);
  s.ground = {true, 0.2, 4.0, 80.0, 0.02, 0.9};
  s.clutter = {3, 0.12, 0.9, 0.6};
  s.blobs.push_back({{1.0, 2.0, 0.3}, 0.2});
  s.walls.push_back({{0.0, 6.0, 0.0}, {0.0, -1.0, 0.1}});
  s.camera.portrait = true;
  s.camera.target_tree_id = 5;
  s.camera.distance_m = 3.3;
  s.camera.height_m = 1.25;
  s.camera.azimuth_deg = 10.0;
  s.camera.position_m = Eigen::Vector3d(0.5, -3.0, 1.3);
  s.camera.yaw_deg = 80.0;
  s.camera.pitch_deg = -7.0;
  s.camera.roll_deg = 4.0;
  s.walk = {7, 15.0, 1.2, 30.0, 0.8, 0.03};
  s.noise.model = NoiseSpec::Model::kStereo;
  s.noise.subpixel_px = 0.1;
  s.noise.baseline_m = 0.05;
  s.noise.flying_pixel_prob = 0.2;
  s.noise.stereo_shadow = false;
  s.noise.hole_fraction = 0.01;
  s.noise.tof_sigma_m = 0.02;
  s.noise.tof_sigma_per_m = 0.003;
  s.noise.tof_smooth_px = 2.0;
  s.noise.tof_edge_blur_prob = 0.4;
  s.noise.min_range_m = 0.3;
  s.noise.max_range_m = 8.0;
  s.Check();
  const Scene r = ParseSceneJson(SceneToJson(s));
  EXPECT_EQ(r.name, s.name);
  EXPECT_EQ(r.seed, s.seed);
  EXPECT_EQ(r.depth_scale_m, s.depth_scale_m);
  EXPECT_EQ(r.render_rgb, s.render_rgb);
  ASSERT_EQ(r.stems.size(), 1u);
  const StemSpec& a = r.stems[0];
  EXPECT_EQ(a.tree_id, 5);
  EXPECT_EQ(a.position_m, st.position_m);
  EXPECT_EQ(a.dbh_m, st.dbh_m);
  EXPECT_EQ(a.taper_cm_per_m, st.taper_cm_per_m);
  EXPECT_EQ(a.height_m, st.height_m);
  EXPECT_EQ(a.lean_deg, st.lean_deg);
  EXPECT_EQ(a.lean_azimuth_deg, st.lean_azimuth_deg);
  EXPECT_EQ(a.ellipticity, st.ellipticity);
  EXPECT_EQ(a.ellipse_azimuth_deg, st.ellipse_azimuth_deg);
  EXPECT_EQ(a.bark.amplitude_m, st.bark.amplitude_m);
  EXPECT_EQ(a.bark.ridges, st.bark.ridges);
  EXPECT_EQ(a.bark.vertical_wavelength_m, st.bark.vertical_wavelength_m);
  EXPECT_EQ(a.flare.amplitude, st.flare.amplitude);
  EXPECT_EQ(a.flare.decay_height_m, st.flare.decay_height_m);
  EXPECT_EQ(a.flare.lobes, st.flare.lobes);
  EXPECT_EQ(a.flare.lobe_amplitude, st.flare.lobe_amplitude);
  EXPECT_EQ(a.flare.lobe_azimuth_deg, st.flare.lobe_azimuth_deg);
  ASSERT_EQ(a.sweeps.size(), 1u);
  EXPECT_EQ(a.sweeps[0].shape, SweepSpec::Shape::kCurve);
  EXPECT_EQ(a.sweeps[0].amplitude_m, 0.05);
  EXPECT_EQ(a.sweeps[0].azimuth_deg, 120.0);
  EXPECT_EQ(a.sweeps[0].start_height_m, 0.8);
  EXPECT_EQ(a.sweeps[0].end_height_m, 3.1);
  ASSERT_EQ(a.stubs.size(), 1u);
  EXPECT_EQ(a.stubs[0].height_m, 2.2);
  EXPECT_EQ(a.stubs[0].azimuth_deg, 45.0);
  EXPECT_EQ(a.stubs[0].elevation_deg, 30.0);
  EXPECT_EQ(a.stubs[0].length_m, 0.09);
  EXPECT_EQ(a.stubs[0].diameter_m, 0.025);
  EXPECT_EQ(r.ground.enabled, true);
  EXPECT_EQ(r.ground.height_at_origin_m, 0.2);
  EXPECT_EQ(r.ground.slope_deg, 4.0);
  EXPECT_EQ(r.ground.slope_azimuth_deg, 80.0);
  EXPECT_EQ(r.ground.roughness_m, 0.02);
  EXPECT_EQ(r.ground.roughness_wavelength_m, 0.9);
  EXPECT_EQ(r.clutter.undergrowth_blobs, 3);
  EXPECT_EQ(r.clutter.undergrowth_radius_m, 0.12);
  EXPECT_EQ(r.clutter.undergrowth_spread_m, 0.9);
  EXPECT_EQ(r.clutter.undergrowth_max_height_m, 0.6);
  ASSERT_EQ(r.blobs.size(), 1u);
  EXPECT_EQ(r.blobs[0].centre_m, s.blobs[0].centre_m);
  EXPECT_EQ(r.blobs[0].radius_m, 0.2);
  ASSERT_EQ(r.walls.size(), 1u);
  EXPECT_EQ(r.walls[0].point_m, s.walls[0].point_m);
  EXPECT_EQ(r.walls[0].normal, s.walls[0].normal);
  EXPECT_EQ(r.camera.sensor, "iphone-lidar");
  EXPECT_EQ(r.camera.portrait, true);
  EXPECT_EQ(r.camera.target_tree_id, 5);
  EXPECT_EQ(r.camera.distance_m, 3.3);
  EXPECT_EQ(r.camera.height_m, 1.25);
  EXPECT_EQ(r.camera.azimuth_deg, 10.0);
  ASSERT_TRUE(r.camera.position_m.has_value());
  EXPECT_EQ(*r.camera.position_m, *s.camera.position_m);
  EXPECT_EQ(r.camera.yaw_deg, 80.0);
  EXPECT_EQ(r.camera.pitch_deg, -7.0);
  EXPECT_EQ(r.camera.roll_deg, 4.0);
  EXPECT_EQ(r.walk.num_frames, 7);
  EXPECT_EQ(r.walk.fps, 15.0);
  EXPECT_EQ(r.walk.speed_m_s, 1.2);
  EXPECT_EQ(r.walk.direction_deg, 30.0);
  EXPECT_EQ(r.walk.jitter_deg, 0.8);
  EXPECT_EQ(r.walk.bob_m, 0.03);
  EXPECT_EQ(r.noise.model, NoiseSpec::Model::kStereo);
  EXPECT_EQ(r.noise.subpixel_px, 0.1);
  EXPECT_EQ(r.noise.baseline_m, 0.05);
  EXPECT_EQ(r.noise.flying_pixel_prob, 0.2);
  EXPECT_EQ(r.noise.stereo_shadow, false);
  EXPECT_EQ(r.noise.hole_fraction, 0.01);
  EXPECT_EQ(r.noise.tof_sigma_m, 0.02);
  EXPECT_EQ(r.noise.tof_sigma_per_m, 0.003);
  EXPECT_EQ(r.noise.tof_smooth_px, 2.0);
  EXPECT_EQ(r.noise.tof_edge_blur_prob, 0.4);
  EXPECT_EQ(r.noise.min_range_m, 0.3);
  EXPECT_EQ(r.noise.max_range_m, 8.0);
}

TEST(SceneToJson, EveryPresetRoundTrips) {
  for (const ScenePreset& preset : ScenePresets()) {
    const Scene s = ParseSceneJson(preset.json);
    const std::string text = SceneToJson(s);
    EXPECT_EQ(SceneToJson(ParseSceneJson(text)), text) << preset.name;
  }
}

}  // namespace
}  // namespace forsense3d::synth
