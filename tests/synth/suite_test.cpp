#include "forsense3d/synth/suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "../test_util.hpp"
#include "forsense3d/eval/bins.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"

namespace forsense3d::synth {
namespace {

TEST(SuiteScenes, CoverTheRequestedRangesAndAreReproducible) {
  SuiteParams p;
  p.num_captures = 30;
  const std::vector<Scene> a = SuiteScenes(p), b = SuiteScenes(p);
  ASSERT_EQ(a.size(), 30u);
  double max_tilt = 0.0, min_d = 1e9, max_d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(SceneToJson(a[i]), SceneToJson(b[i]));
    EXPECT_EQ(a[i].camera.sensor, p.sensors[i % p.sensors.size()]);
    EXPECT_EQ(a[i].walk.num_frames, p.frames_per_capture);
    const double tilt = std::hypot(a[i].camera.pitch_deg, a[i].camera.roll_deg);
    EXPECT_LE(tilt, p.max_tilt_deg + 1e-9);
    max_tilt = std::max(max_tilt, tilt);
    min_d = std::min(min_d, a[i].camera.distance_m);
    max_d = std::max(max_d, a[i].camera.distance_m);
  }
  EXPECT_GT(max_tilt, 15.0);
  EXPECT_GE(min_d, p.min_distance_m);
  EXPECT_LE(max_d, p.max_distance_m);
  EXPECT_GT(max_d - min_d, 2.0);
  p.seed = 7;
  EXPECT_NE(SceneToJson(SuiteScenes(p)[0]), SceneToJson(a[0]));
}

TEST(SuiteScenes, AFormSuiteBowsEveryStemInEachDirectionInTurn) {
  SuiteParams p;
  p.num_captures = 6;
  p.form = true;
  p.sensors = {"iphone-lidar"};
  const std::vector<Scene> scenes = SuiteScenes(p);
  const char* kExpected[3] = {"across", "towards/away", "oblique"};
  for (size_t i = 0; i < scenes.size(); ++i) {
    ASSERT_EQ(scenes[i].stems[0].sweeps.size(), 1u);
    EXPECT_GE(scenes[i].stems[0].sweeps[0].amplitude_m, 0.02);
    const CaptureSynthesizer synth(scenes[i]);
    const FrameTruth t = synth.RenderFrame(0).truth;
    ASSERT_EQ(t.sweep_azimuth_deg.size(), 1u);
    EXPECT_EQ(SweepBin(synth.TreeTruths()[0].max_sagitta_cm, t.sweep_azimuth_deg[0]),
              kExpected[i % 3])
        << "scene " << i << ", azimuth " << t.sweep_azimuth_deg[0];
  }
  // The standard suite is what it was before the option existed (values its scenes had then,
  // seed 2026): the random draws keep their order.
  SuiteParams q;
  q.num_captures = 2;
  const std::vector<Scene> standard = SuiteScenes(q);
  EXPECT_DOUBLE_EQ(standard[0].stems[0].dbh_m, 0.35224888864795356);
  EXPECT_DOUBLE_EQ(standard[0].camera.distance_m, 1.1206400027379542);
  ASSERT_EQ(standard[0].stems[0].sweeps.size(), 1u);
  EXPECT_DOUBLE_EQ(standard[0].stems[0].sweeps[0].amplitude_m, 0.008476822405857346);
  EXPECT_DOUBLE_EQ(standard[1].stems[0].dbh_m, 0.29655998006431783);
  EXPECT_TRUE(standard[1].stems[0].sweeps.empty());
  EXPECT_DOUBLE_EQ(standard[0].stems[0].flare.amplitude, 0.0);
}

TEST(SuiteScenes, FieldConditionsChangeTheStandardScenes) {
  SuiteParams p;
  p.num_captures = 12;
  p.sensors = {"d455-848x480", "iphone-lidar"};
  const std::vector<Scene> standard = SuiteScenes(p);
  for (const std::string& c : FieldConditions()) {
    SCOPED_TRACE(c);
    p.condition = c;
    const std::vector<Scene> field = SuiteScenes(p);
    ASSERT_EQ(field.size(), standard.size());
    for (size_t i = 0; i < field.size(); ++i) {
      const Scene& f = field[i];
      const Scene& s = standard[i];
      EXPECT_EQ(f.camera.sensor, s.camera.sensor);  // the same scene, changed
      EXPECT_EQ(f.stems[0].lean_deg, s.stems[0].lean_deg);
      const Scene round = ParseSceneJson(SceneToJson(f));
      EXPECT_EQ(SceneToJson(round), SceneToJson(f));
      if (c == "no-gravity") EXPECT_FALSE(f.record_gravity);
      if (c == "no-ground") {
        EXPECT_FALSE(f.ground.enabled);
        // Aimed at 1.4 m on the stem.
        EXPECT_NEAR(
            f.camera.height_m + f.camera.distance_m * std::tan(f.camera.pitch_deg * M_PI / 180.0),
            1.4,
            1e-9);
      }
      if (c == "base") EXPECT_LE(f.camera.height_m, 0.6);
      if (c == "thin") EXPECT_LE(f.stems[0].dbh_m, 0.15);
      if (c == "sparse") {
        EXPECT_GE(f.noise.sample_fraction, 0.15);
        EXPECT_LE(f.noise.sample_fraction, 0.25);
      }
      if (c == "tof-3.5m") EXPECT_EQ(f.noise.max_range_m, 3.5);
    }
  }
  p.condition = "fog";
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

TEST(WriteSuite, FieldConditionsReachTheCaptures) {
  testing::TempDir tmp;
  SuiteParams p;
  p.num_captures = 2;
  p.frames_per_capture = 1;
  p.sensors = {"iphone-lidar"};
  p.condition = "no-gravity";
  WriteSuite(p, tmp / "g", false);
  EXPECT_FALSE(OpenCapture(tmp / "g/suite-000").Gravity(0).has_value());
  p.condition = "sparse";
  WriteSuite(p, tmp / "s", false);
  const Capture cap = OpenCapture(tmp / "s/suite-000");
  const DepthImage d = ReadDepthFrame(cap, 0);
  const CaptureSynthesizer synth(SuiteScenes(p)[0]);
  const double share = static_cast<double>(d.NumValid()) /
                       static_cast<double>(synth.RenderFrame(0).exact.depth.NumValid());
  EXPECT_NEAR(share, SuiteScenes(p)[0].noise.sample_fraction, 0.05);
}

TEST(SuiteScenes, BadParametersAreNamed) {
  SuiteParams p;
  p.sensors = {"no-such-sensor"};
  EXPECT_THROW(SuiteScenes(p), std::invalid_argument);
  p = SuiteParams();
  p.num_captures = 0;
  EXPECT_THROW(SuiteScenes(p), std::invalid_argument);
}

TEST(WriteSuite, WritesCapturesWithTruthAndAnIndex) {
  testing::TempDir tmp;
  SuiteParams p;
  p.num_captures = 2;
  p.frames_per_capture = 1;
  p.sensors = {"iphone-lidar"};
  int calls = 0;
  WriteSuite(p, tmp / "suite", false, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 2);
  for (const char* name : {"suite-000", "suite-001"}) {
    const Capture cap = OpenCapture(tmp / (std::string("suite/") + name));
    ASSERT_FALSE(cap.truth_path.empty());
    const CaptureTruth t = ReadTruth(cap.truth_path);
    ASSERT_EQ(t.frames.size(), 1u);
    ASSERT_EQ(t.frames[0].distances_m.size(), 1u);
    EXPECT_TRUE(std::filesystem::exists(tmp / (std::string("suite/") + name + "/scene.json")));
  }
  EXPECT_TRUE(std::filesystem::exists(tmp / "suite/suite.json"));
  EXPECT_THROW(WriteSuite(p, tmp / "suite", false), std::runtime_error);
}

}  // namespace
}  // namespace forsense3d::synth
