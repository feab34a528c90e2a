#include "forsense3d/synth/generate.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../test_util.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/synth/presets.hpp"

namespace forsense3d::synth {
namespace {

Scene SmallScene(uint64_t seed) {
  Scene s = ParseSceneJson(ScenePresetByName("iphone-single").json);
  s.seed = seed;
  s.walk.num_frames = 2;
  return s;
}

TEST(CaptureSynthesizer, SameSeedSameFramesOtherSeedOtherNoise) {
  const CaptureSynthesizer a(SmallScene(5)), b(SmallScene(5)), c(SmallScene(6));
  const SyntheticFrame fa = a.RenderFrame(1), fb = b.RenderFrame(1), fc = c.RenderFrame(1);
  EXPECT_EQ(fa.depth.depth_m, fb.depth.depth_m);
  // The seed draws the ground roughness and the noise, not the stem.
  EXPECT_EQ(a.TreeTruths()[0].dbh_cm, c.TreeTruths()[0].dbh_cm);
  EXPECT_NE(fa.depth.depth_m, fc.depth.depth_m);
  // Frames of one capture get independent noise.
  EXPECT_NE(a.RenderFrame(0).depth.depth_m, fa.depth.depth_m);
}

TEST(CaptureSynthesizer, TruthComesFromTheStemGeometry) {
  const CaptureSynthesizer s(SmallScene(5));
  const std::vector<TreeTruth> t = s.TreeTruths();
  ASSERT_EQ(t.size(), 1u);
  const StemGeometry& g = s.geometry().stems()[0];
  EXPECT_NEAR(t[0].dbh_cm, 100.0 * g.CaliperDiameter(1.4), 1e-12);
  EXPECT_NEAR(t[0].d030_cm, 100.0 * g.CaliperDiameter(0.3), 1e-12);
  EXPECT_NEAR(t[0].d270_cm, 100.0 * g.CaliperDiameter(2.7), 1e-12);
  // 25 cm with 1 cm/m taper; ellipticity keeps the mean caliper; bark adds its ridges.
  EXPECT_NEAR(t[0].dbh_cm, 25.0, 0.4);
  EXPECT_NEAR(t[0].d030_cm - t[0].d270_cm, 2.4, 0.1);
  EXPECT_NEAR(t[0].straightness_3d, 1.0, 1e-9);
}

TEST(CaptureSynthesizer, FormTruthSeenFromTheCamera) {
  // A 3 cm bow towards the camera (aimed from azimuth -90, so towards is -y) on a stem leaning
  // 5 degrees to the camera's right (+x seen from -y).
  Scene s = SmallScene(5);
  s.walk.num_frames = 1;
  s.camera.azimuth_deg = -90.0;
  s.stems[0].sweeps.clear();
  SweepSpec bow;
  bow.amplitude_m = 0.03;
  bow.azimuth_deg = -90.0;
  s.stems[0].sweeps.push_back(bow);
  s.stems[0].lean_deg = 5.0;
  s.stems[0].lean_azimuth_deg = 0.0;
  const CaptureSynthesizer synth(s);
  EXPECT_NEAR(synth.TreeTruths()[0].max_sagitta_cm, 3.0, 0.05);
  const FrameTruth t = synth.RenderFrame(0).truth;
  ASSERT_EQ(t.sweep_azimuth_deg.size(), 1u);
  const double az = t.sweep_azimuth_deg[0];
  EXPECT_LT(std::min(az, 360.0 - az), 3.0) << az;  // towards the camera
  EXPECT_NEAR(t.lean_azimuth_deg[0], 90.0, 3.0);   // to its right
  ASSERT_EQ(t.stem_span_m.size(), 1u);
  EXPECT_LT(t.stem_span_m[0][0], 0.5);  // this close camera sees the stem from 0.4 m
  EXPECT_GT(t.stem_span_m[0][1], 1.4);
}

TEST(CaptureSynthesizer, AimedCameraStandsAtTheRequestedDistanceAndHeight) {
  const CaptureSynthesizer s(SmallScene(5));
  const CameraPose p = s.Pose(0);
  const Eigen::Vector3d centre = s.geometry().stems()[0].Centre(1.4);
  EXPECT_NEAR((p.position_m - centre).head<2>().norm(), 1.5, 1e-9);
  EXPECT_NEAR(p.position_m.z(), 1.4, 1e-9);
  // Portrait: gravity along the image x axis, and the stem in the middle of the frame.
  EXPECT_TRUE(p.GravityInCamera().isApprox(Eigen::Vector3d(1, 0, 0), 1e-9));
  const SyntheticFrame f = s.RenderFrame(0);
  const Intrinsics& k = s.intrinsics();
  const size_t centre_px = static_cast<size_t>(k.height_px / 2) * k.width_px + k.width_px / 2;
  EXPECT_EQ(f.exact.kind[centre_px], static_cast<uint8_t>(HitKind::kStem));
  EXPECT_NEAR(f.exact.depth.depth_m[centre_px], 1.5 - 0.125, 0.01);
  ASSERT_EQ(f.truth.tree_ids.size(), 1u);
  EXPECT_GT(f.truth.stem_pixels[0], 1000);
}

TEST(CaptureSynthesizer, WalkBySeesTheTreesInTurn) {
  Scene s = ParseSceneJson(ScenePresetByName("d455-walkby").json);
  const CaptureSynthesizer synth(s);
  const SyntheticFrame first = synth.RenderFrame(20);  // x = -1.0 m: near tree 1
  const SyntheticFrame last = synth.RenderFrame(280);  // x = 12.0 m: near tree 3
  ASSERT_FALSE(first.truth.tree_ids.empty());
  ASSERT_FALSE(last.truth.tree_ids.empty());
  EXPECT_EQ(first.truth.tree_ids.front(), "1");
  EXPECT_EQ(last.truth.tree_ids.back(), "3");
  EXPECT_NEAR(last.timestamp_s - first.timestamp_s, 260.0 / 30.0, 1e-9);
  EXPECT_NEAR((last.pose.position_m - first.pose.position_m).x(), 1.5 * 260.0 / 30.0, 1e-9);
  // Hand wobble: the gravity seen by the camera changes from frame to frame.
  EXPECT_GT((first.gravity_in_camera - last.gravity_in_camera).norm(), 1e-4);
}

TEST(WriteSyntheticCapture, WritesACaptureThatReadsBack) {
  testing::TempDir tmp;
  const Scene scene = SmallScene(5);
  WriteSyntheticCapture(scene, ScenePresetByName("iphone-single").json, tmp / "cap", false);
  const Capture cap = OpenCapture(tmp / "cap");
  ASSERT_EQ(cap.frames.size(), 2u);
  EXPECT_EQ(cap.info.depth.width_px, 256);
  ASSERT_TRUE(cap.info.rgb.has_value());
  ASSERT_TRUE(cap.info.gravity_in_camera.has_value());
  EXPECT_TRUE(cap.info.gravity_in_camera->isApprox(Eigen::Vector3d(1, 0, 0), 1e-9));
  const CaptureSynthesizer synth(scene);
  const SyntheticFrame f = synth.RenderFrame(1);
  const DepthImage d = ReadDepthFrame(cap, 1);
  for (size_t i = 0; i < d.depth_m.size(); ++i) {
    if (f.depth.depth_m[i] > 0.0f && f.depth.depth_m[i] < 65.0f) {
      ASSERT_NEAR(d.depth_m[i], f.depth.depth_m[i], 0.0005 + 1e-6);
    } else {
      ASSERT_EQ(d.depth_m[i], 0.0f);
    }
  }
  ASSERT_FALSE(cap.truth_path.empty());
  const CaptureTruth truth = ReadTruth(cap.truth_path);
  ASSERT_EQ(truth.trees.size(), 1u);
  EXPECT_NEAR(truth.trees[0].dbh_cm, synth.TreeTruths()[0].dbh_cm, 1e-3);
  ASSERT_EQ(truth.frames.size(), 2u);
  EXPECT_EQ(truth.frames[1].frame, "000001");
  EXPECT_EQ(truth.frames[1].tree_ids, std::vector<TreeId>{"1"});
  // The aim-mode camera stands distance_m from the axis at breast height.
  ASSERT_EQ(truth.frames[1].distances_m.size(), 1u);
  EXPECT_NEAR(truth.frames[1].distances_m[0], scene.camera.distance_m, 0.05);
  EXPECT_NEAR(truth.frames[1].camera_height_m, scene.camera.height_m, 0.05);
}

}  // namespace
}  // namespace forsense3d::synth

namespace forsense3d::synth {
namespace {

TEST(WriteSyntheticCapture, WritesEachFramesCameraPose) {
  testing::TempDir tmp;
  const Scene s = SmallScene(5);
  WriteSyntheticCapture(s, "", tmp / "cap", false);
  const Capture cap = OpenCapture(tmp / "cap");
  const CaptureSynthesizer synth(s);
  ASSERT_EQ(static_cast<int>(cap.frames.size()), synth.num_frames());
  for (int i = 0; i < synth.num_frames(); ++i) {
    const std::optional<CameraPoseInWorld>& p =
        cap.frames[static_cast<size_t>(i)].world_from_camera;
    ASSERT_TRUE(p.has_value());
    const CameraPose truth = synth.RenderFrame(i).pose;
    EXPECT_TRUE(p->rotation.isApprox(truth.world_from_camera, 1e-12));
    EXPECT_TRUE(p->position_m.isApprox(truth.position_m, 1e-12));
  }
}

TEST(BundledExamples, MatchWhatTheirPresetsRenderNow) {
  // datasets/examples is made by scripts/make-examples.sh; this catches a stale example.
  for (const char* name : {"d455-single", "iphone-single"}) {
    SCOPED_TRACE(name);
    const Capture cap =
        OpenCapture(std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/" + name);
    const CaptureSynthesizer synth(ParseSceneJson(ScenePresetByName(name).json));
    ASSERT_EQ(static_cast<int>(cap.frames.size()), synth.num_frames());
    for (int i = 0; i < synth.num_frames(); ++i) {
      const DepthImage stored = ReadDepthFrame(cap, static_cast<size_t>(i));
      const SyntheticFrame f = synth.RenderFrame(i);
      int differ = 0;
      for (size_t p = 0; p < stored.depth_m.size(); ++p) {
        const float z = f.depth.depth_m[p] < 65.5f ? f.depth.depth_m[p] : 0.0f;
        differ += std::abs(stored.depth_m[p] - z) > 0.0011f;
      }
      // Transcendental functions may round differently on another libm: allow a few pixels.
      EXPECT_LE(differ, static_cast<int>(stored.depth_m.size() / 1000)) << "frame " << i;
    }
  }
}

}  // namespace
}  // namespace forsense3d::synth

namespace forsense3d::synth {
namespace {

TEST(CaptureSynthesizer, RendersARegisteredColourImage) {
  Scene s = ParseSceneJson(ScenePresetByName("d455-landscape").json);
  s.render_rgb = true;
  s.walk.num_frames = 1;
  const CaptureSynthesizer synth(s);
  const RgbImage img = synth.RenderRgb(0);
  const Intrinsics& k = *synth.sensor().rgb;
  ASSERT_EQ(img.width_px, k.width_px);
  // The image centre sees the stem (bark brown: red > blue), the top corner the sky (blue).
  const uint8_t* c = img.at(k.width_px / 2, k.height_px / 2);
  EXPECT_GT(c[0], c[2]);
  const uint8_t* sky = img.at(5, 5);
  EXPECT_GT(sky[2], sky[0]);
  // Same seed, same image.
  EXPECT_EQ(CaptureSynthesizer(s).RenderRgb(0).rgb, img.rgb);
  testing::TempDir tmp;
  WriteSyntheticCapture(s, "", tmp / "cap", false);
  EXPECT_EQ(ReadRgbFrame(OpenCapture(tmp / "cap"), 0).rgb, img.rgb);
}

}  // namespace
}  // namespace forsense3d::synth
