#include "forsense3d/pipeline/odometry.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "../test_util.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/pipeline/measure_capture.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"

namespace forsense3d {
namespace {

/// The d455-walkby preset (three stems 5.5 m apart, walked past 2.5 m away, with hand wobble)
/// at 15 fps. Rendered once for all the tests of this file (each runs in its own process):
/// kept in the temporary folder under the scene's hash, moved there whole once written.
const std::string& WalkDir() {
  static const std::string dir = [] {
    const std::string json = synth::ScenePresetByName("d455-walkby").json;
    synth::Scene scene = synth::ParseSceneJson(json);
    scene.walk.num_frames /= 2;
    scene.walk.fps /= 2.0;
    const std::string scene_json = synth::SceneToJson(scene);
    const std::filesystem::path cached =
        std::filesystem::temp_directory_path() /
        ("forsense3d-odometry-walk-" + std::to_string(std::hash<std::string>{}(scene_json)));
    if (!std::filesystem::exists(cached / "frames.csv")) {
      testing::TempDir tmp;
      synth::WriteSyntheticCapture(scene, scene_json, tmp / "walk", false);
      std::error_code ec;  // another test's process may have put it there first
      std::filesystem::rename(tmp / "walk", cached, ec);
    }
    return cached.string();
  }();
  return dir;
}

std::vector<std::optional<CameraPoseInWorld>> PosesOf(const Capture& cap) {
  std::vector<std::optional<CameraPoseInWorld>> poses;
  for (const FrameInfo& f : cap.frames) poses.push_back(f.world_from_camera);
  return poses;
}

Capture WithoutPoses(Capture cap) {
  for (FrameInfo& f : cap.frames) f.world_from_camera.reset();
  return cap;
}

TEST(Odometry, OneStepIsTheCamerasMotionBetweenTwoFrames) {
  const Capture cap = OpenCapture(WalkDir());
  const size_t a = 20, b = 21;
  const CameraPoseInWorld& pa = *cap.frames[a].world_from_camera;
  const CameraPoseInWorld& pb = *cap.frames[b].world_from_camera;
  const Eigen::Matrix3d r_true = pa.rotation.transpose() * pb.rotation;
  const Eigen::Vector3d t_true = pa.rotation.transpose() * (pb.position_m - pa.position_m);
  double rms = -1.0;
  const std::optional<CameraPoseInWorld> s = EstimateOdometryStep(ReadDepthFrame(cap, a),
                                                                  ReadDepthFrame(cap, b),
                                                                  cap.info.depth,
                                                                  OdometryParams{},
                                                                  CameraPoseInWorld{},
                                                                  &rms);
  ASSERT_TRUE(s);
  // A 10 cm step from no guess, on stereo depth with centimetres of noise at 2.5 m.
  EXPECT_LT((s->position_m - t_true).norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(s->rotation.transpose() * r_true).angle() * 180 / M_PI, 0.6);
  EXPECT_GE(rms, 0.0);
  EXPECT_LT(rms, 0.03);
}

TEST(Odometry, AWalkBysPosesFromItsDepthFramesDriftLittle) {
  // 15 m walked at 15 fps: the estimate ends within 3% of the path (0.25 m when written).
  const Capture cap = OpenCapture(WalkDir());
  const OdometryResult r = EstimateCameraPoses(WithoutPoses(cap), OdometryParams{});
  const OdometryDrift d = MeasureOdometryDrift(r.world_from_camera, PosesOf(cap));
  EXPECT_EQ(r.steps.front(), OdometryStep::kFirst);
  EXPECT_EQ(r.num_kept, 0);
  EXPECT_EQ(r.num_icp, static_cast<int>(cap.frames.size()) - 1);
  EXPECT_LT(d.end_error_percent(), 3.0);
  EXPECT_NEAR(r.path_length_m, d.path_length_m, 0.03 * d.path_length_m);
  // Two workers give the same poses (each chains fixed runs of frames).
  const OdometryResult r2 = EstimateCameraPoses(WithoutPoses(cap), OdometryParams{}, 2);
  for (size_t i = 0; i < r.world_from_camera.size(); ++i) {
    ASSERT_TRUE(r2.world_from_camera[i]);
    EXPECT_EQ(r2.world_from_camera[i]->position_m, r.world_from_camera[i]->position_m) << i;
  }
}

TEST(Odometry, AnUnreadableFrameHasNoPoseAndTheWalkGoesOn) {
  testing::TempDir tmp;
  std::filesystem::copy(WalkDir(), tmp / "walk", std::filesystem::copy_options::recursive);
  Capture cap = OpenCapture(tmp / "walk");
  const size_t bad = 40;
  std::ofstream(cap.frames[bad].depth_path, std::ios::binary | std::ios::trunc) << "not a png";
  const OdometryResult r = EstimateCameraPoses(WithoutPoses(cap), OdometryParams{});
  EXPECT_FALSE(r.world_from_camera[bad]);
  EXPECT_EQ(r.steps[bad], OdometryStep::kUnreadable);
  EXPECT_EQ(r.num_unreadable, 1);
  EXPECT_EQ(r.steps[bad + 1], OdometryStep::kIcp);  // stepped from the frame before
  const OdometryDrift d = MeasureOdometryDrift(r.world_from_camera, PosesOf(cap));
  EXPECT_LT(d.end_error_percent(), 3.0);
}

TEST(Odometry, AWalkByWithoutPosesIsTrackedOnTheEstimatedOnes) {
  // The walk measured as a D455 recording gives it: no poses. Three trees, each once, in
  // walking order, placed in the odometry's world, 5.5 m apart.
  const Capture cap = WithoutPoses(OpenCapture(WalkDir()));
  MeasureOptions options;
  options.all_trees = true;
  const CaptureMeasurement m = MeasureCapture(cap, options);
  ASSERT_TRUE(m.odometry);
  EXPECT_EQ(m.odometry->icp_steps, static_cast<int>(cap.frames.size()) - 1);
  EXPECT_GT(m.odometry->path_length_m, 10.0);
  ASSERT_EQ(m.trees.size(), 3u);
  for (const TreeRow& t : m.trees) EXPECT_EQ(t.position_frame, "odometry");
  auto at = [&](int k) {
    return Eigen::Vector3d(
        m.trees[k].position_m[0], m.trees[k].position_m[1], m.trees[k].position_m[2]);
  };
  EXPECT_NEAR((at(1) - at(0)).norm(), 5.5, 0.2);
  EXPECT_NEAR((at(2) - at(1)).norm(), 5.5, 0.2);
  ASSERT_TRUE(m.survey);
  EXPECT_EQ(m.survey->position_frame, "odometry");
  // Switched off: tracked in the camera frame, as before.
  options.estimate_poses = false;
  EXPECT_FALSE(MeasureCapture(cap, options).odometry);
}

}  // namespace
}  // namespace forsense3d
