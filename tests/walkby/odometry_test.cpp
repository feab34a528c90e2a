#include "forsense3d/walkby/odometry.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <new>
#include <stdexcept>

#include "../test_util.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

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
    // One process renders it while the others (ctest -j runs them side by side) wait on the
    // lock, then read it: the render is not done twice.
    const std::string lock_path = cached.string() + ".lock";
    const int lock = ::open(lock_path.c_str(), O_CREAT | O_RDWR, 0644);
    if (lock >= 0) ::flock(lock, LOCK_EX);
    if (!std::filesystem::exists(cached / "frames.csv")) {
      testing::TempDir tmp;
      synth::WriteSyntheticCapture(scene, scene_json, tmp / "walk", false);
      std::error_code ec;  // another test's process may have put it there first
      std::filesystem::rename(tmp / "walk", cached, ec);
    }
    if (lock >= 0) ::close(lock);  // releases the lock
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

TEST(Odometry, AStepTheViewCannotSeeIsTakenFromTheGuess) {
  // A flat wall 3 m in front of the camera, then 5 cm nearer: the depth says how far the
  // camera moved towards it, nothing of its shifts along it. Those come from the guess.
  Intrinsics k;
  k.width_px = 320;
  k.height_px = 240;
  k.fx_px = k.fy_px = 250.0;
  k.cx_px = 160.0;
  k.cy_px = 120.0;
  const DepthImage far(k.width_px, k.height_px, 3.0f), near(k.width_px, k.height_px, 2.95f);
  for (const double sideways_m : {0.0, 0.1}) {
    CameraPoseInWorld guess;
    guess.position_m = Eigen::Vector3d(sideways_m, 0.0, 0.0);
    const std::optional<CameraPoseInWorld> s =
        EstimateOdometryStep(far, near, k, OdometryParams{}, guess);
    ASSERT_TRUE(s) << sideways_m;
    EXPECT_NEAR(s->position_m.z(), 0.05, 0.005) << sideways_m;
    EXPECT_NEAR(s->position_m.x(), sideways_m, 1e-6) << sideways_m;
    EXPECT_NEAR(s->position_m.y(), 0.0, 1e-6) << sideways_m;
    EXPECT_LT(Eigen::AngleAxisd(s->rotation).angle(), 1e-6) << sideways_m;
  }
}

TEST(Odometry, DriftIsTheEstimatesErrorAfterItsStartIsPlaced) {
  // A straight 20 m walk along x; the estimate starts elsewhere (its own world) and walks 2%
  // too far: 0.4 m at the end, 2% over every 5 m stretch.
  std::vector<std::optional<CameraPoseInWorld>> truth, estimate;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int i = 0; i <= 200; ++i) {
    CameraPoseInWorld t, e;
    t.position_m = Eigen::Vector3d(0.1 * i, 0.0, 1.4);
    e.rotation = turn;
    e.position_m = turn * Eigen::Vector3d(0.102 * i, 0.0, 0.0) + Eigen::Vector3d(5.0, 1.0, 0.0);
    truth.push_back(t);
    estimate.push_back(i == 50 ? std::nullopt : std::optional<CameraPoseInWorld>(e));
  }
  const OdometryDrift d = MeasureOdometryDrift(estimate, truth);
  EXPECT_NEAR(d.path_length_m, 20.0, 1e-9);
  EXPECT_NEAR(d.end_error_m, 0.4, 1e-9);
  EXPECT_NEAR(d.end_error_percent(), 2.0, 1e-6);
  EXPECT_NEAR(d.max_error_m, 0.4, 1e-9);
  EXPECT_NEAR(d.end_heading_error_deg, 0.0, 1e-9);
  EXPECT_NEAR(d.segment_error_percent, 2.0, 1e-6);
  EXPECT_GT(d.num_segments, 100);
}

TEST(Odometry, OneStepIsTheCamerasMotionBetweenTwoFrames) {
  const Capture cap = OpenCapture(WalkDir());
  const size_t a = 20, b = 21;
  const CameraPoseInWorld& pa = *cap.frames[a].world_from_camera;
  const CameraPoseInWorld& pb = *cap.frames[b].world_from_camera;
  const Eigen::Matrix3d r_true = pa.rotation.transpose() * pb.rotation;
  const Eigen::Vector3d t_true = pa.rotation.transpose() * (pb.position_m - pa.position_m);
  // The guess: the previous frame's shift (as the chain makes it), 1 cm off the truth's.
  const CameraPoseInWorld& p0 = *cap.frames[a - 1].world_from_camera;
  CameraPoseInWorld guess;
  guess.position_m = p0.rotation.transpose() * (pa.position_m - p0.position_m);
  ASSERT_LT((guess.position_m - t_true).norm(), 0.02);
  double rms = -1.0;
  const std::optional<CameraPoseInWorld> s = EstimateOdometryStep(ReadDepthFrame(cap, a),
                                                                  ReadDepthFrame(cap, b),
                                                                  cap.info.depth,
                                                                  OdometryParams{},
                                                                  guess,
                                                                  &rms);
  ASSERT_TRUE(s);
  // A 10 cm step, on stereo depth with centimetres of noise at 2.5 m.
  EXPECT_LT((s->position_m - t_true).norm(), 0.01);
  EXPECT_LT(Eigen::AngleAxisd(s->rotation.transpose() * r_true).angle() * 180 / M_PI, 0.6);
  EXPECT_GE(rms, 0.0);
  EXPECT_LT(rms, 0.03);
}

TEST(Odometry, AWalkBysPosesFromItsDepthFramesDriftLittle) {
  // 15 m walked at 15 fps: the estimate ends within 10% of the path (6.7%, 1.0 m, when
  // written: the walk's start and end see little but ground), within 5% over 5 m stretches
  // (2.9%).
  const Capture cap = OpenCapture(WalkDir());
  const OdometryResult r = EstimateCameraPoses(WithoutPoses(cap), OdometryParams{});
  const OdometryDrift d = MeasureOdometryDrift(r.world_from_camera, PosesOf(cap));
  EXPECT_EQ(r.steps.front(), OdometryStep::kFirst);
  EXPECT_LE(r.num_kept, 3);  // ICP refused at most 2% of the steps
  EXPECT_EQ(r.num_icp + r.num_kept, static_cast<int>(cap.frames.size()) - 1);
  EXPECT_LT(d.end_error_percent(), 10.0);
  EXPECT_LT(d.segment_error_percent, 5.0);
  EXPECT_GT(d.num_segments, 50);
  EXPECT_NEAR(r.path_length_m, d.path_length_m, 0.05 * d.path_length_m);
  // Two workers give the same poses (each chains fixed runs of frames).
  const OdometryResult r2 = EstimateCameraPoses(WithoutPoses(cap), OdometryParams{}, 2);
  for (size_t i = 0; i < r.world_from_camera.size(); ++i) {
    ASSERT_TRUE(r2.world_from_camera[i]);
    EXPECT_EQ(r2.world_from_camera[i]->position_m, r.world_from_camera[i]->position_m) << i;
  }
}

TEST(Odometry, TheIcpLoopGivesOpenCvsOwnStepsToTheBit) {
  // The module's ICP loop (point lists) against OpenCV's (rgbd::ICPOdometry::compute) on the
  // walk, and with two pyramid levels: every pose the same to the bit, every step found alike.
  const Capture cap = WithoutPoses(OpenCapture(WalkDir()));
  for (const std::vector<int>& iterations : {std::vector<int>{7, 7, 7, 10}, {3, 5}}) {
    OdometryParams own, opencv;
    own.icp_iterations = opencv.icp_iterations = iterations;
    opencv.opencv_icp_loop = true;
    const OdometryResult a = EstimateCameraPoses(cap, own), b = EstimateCameraPoses(cap, opencv);
    ASSERT_EQ(a.world_from_camera.size(), b.world_from_camera.size());
    EXPECT_EQ(a.num_icp, b.num_icp);
    EXPECT_GT(a.num_icp, static_cast<int>(cap.frames.size()) / 2);
    EXPECT_EQ(a.num_remapped, b.num_remapped);
    EXPECT_EQ(a.mean_icp_rms_m, b.mean_icp_rms_m);
    for (size_t i = 0; i < a.world_from_camera.size(); ++i) {
      ASSERT_TRUE(a.world_from_camera[i] && b.world_from_camera[i]) << i;
      EXPECT_EQ(a.steps[i], b.steps[i]) << i;
      EXPECT_EQ(a.world_from_camera[i]->rotation, b.world_from_camera[i]->rotation) << i;
      EXPECT_EQ(a.world_from_camera[i]->position_m, b.world_from_camera[i]->position_m) << i;
    }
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
  EXPECT_LT(d.segment_error_percent, 5.0);
}

TEST(Odometry, AWalkByWithoutPosesIsTrackedOnTheEstimatedOnes) {
  // The walk measured as a D455 recording gives it: no poses. Three trees, each once, in
  // walking order, placed in the odometry's world, 5.5 m apart.
  const Capture cap = WithoutPoses(OpenCapture(WalkDir()));
  MeasureOptions options;
  options.all_trees = true;
  const CaptureMeasurement m = MeasureCapture(cap, options);
  ASSERT_TRUE(m.odometry);
  EXPECT_GE(m.odometry->icp_steps, static_cast<int>(cap.frames.size()) - 4);
  EXPECT_GT(m.odometry->path_length_m, 10.0);
  ASSERT_EQ(m.trees.size(), 3u);
  for (const TreeRow& t : m.trees) EXPECT_EQ(t.position_frame, PositionFrame::kOdometry);
  auto at = [&](int k) {
    return Eigen::Vector3d(
        m.trees[k].position_m[0], m.trees[k].position_m[1], m.trees[k].position_m[2]);
  };
  EXPECT_NEAR((at(1) - at(0)).norm(), 5.5, 0.2);
  EXPECT_NEAR((at(2) - at(1)).norm(), 5.5, 0.2);
  ASSERT_TRUE(m.survey);
  EXPECT_EQ(m.survey->position_frame, PositionFrame::kOdometry);
  // Switched off: tracked in the camera frame, as before.
  MeasureOptions off = options;
  off.estimate_poses = false;
  EXPECT_FALSE(MeasureCapture(cap, off).odometry);
}

TEST(Odometry, WhereIcpFailsTheTrackedStemsHoldTheWalk) {
  // Every ICP step refused (a limit no step meets): the camera keeps the last motion (none),
  // and each stem, moving across the view, is held by its tree: three trees, each once.
  const Capture cap = WithoutPoses(OpenCapture(WalkDir()));
  MeasureOptions options;
  options.all_trees = true;
  options.odometry.max_step_translation_m = 1e-6;
  const CaptureMeasurement m = MeasureCapture(cap, options);
  ASSERT_TRUE(m.odometry);
  EXPECT_EQ(m.odometry->icp_steps, 0);
  EXPECT_EQ(m.odometry->kept_steps, static_cast<int>(cap.frames.size()) - 1);
  EXPECT_GT(m.odometry->max_stem_correction_m, 1.0);
  ASSERT_FALSE(m.warnings.empty());
  EXPECT_NE(m.warnings.front().find("ICP failed"), std::string::npos);
  EXPECT_EQ(m.trees.size(), 3u);
  // Without the stems' hold, the trees crowd where the still camera saw them pass: the first
  // and the last stand less than half as far apart as with it (11 m truly).
  options.stem_correction_gain = 0.0;
  const CaptureMeasurement loose = MeasureCapture(cap, options);
  ASSERT_GE(loose.trees.size(), 2u);
  auto span = [](const CaptureMeasurement& c) {
    const auto& a = c.trees.front().position_m;
    const auto& b = c.trees.back().position_m;
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  };
  EXPECT_GT(span(m), 3.0);
  EXPECT_LT(span(loose), 0.5 * span(m));
}

/// The frames of `inner`, except that reading frame `bad` throws what `thrower` throws.
class ThrowingSource : public FrameSource {
 public:
  ThrowingSource(Capture inner, size_t bad, std::function<void()> thrower)
      : inner_(std::move(inner)), bad_(bad), thrower_(std::move(thrower)) {}
  DepthImage ReadDepth(size_t i) const override {
    if (i == bad_) thrower_();
    return ReadDepthFrame(inner_, i);
  }

 private:
  Capture inner_;
  size_t bad_;
  std::function<void()> thrower_;
};

TEST(Odometry, AnExceptionInAChunkReachesTheCallerAndStopsTheOthers) {
  const Capture cap = WithoutPoses(OpenCapture(WalkDir()));
  OdometryParams p;
  p.chunk_frames = 8;
  for (int threads : {1, 2}) {
    Capture c = cap;
    c.source = std::make_shared<ThrowingSource>(
        cap, 20, [] { throw std::runtime_error("injected in frame 20"); });
    try {
      EstimateCameraPoses(c, p, threads);
      FAIL() << "no exception with " << threads << " threads";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("injected"), std::string::npos);
    }
    c.source = std::make_shared<ThrowingSource>(cap, 3, [] { throw std::bad_alloc(); });
    EXPECT_THROW(EstimateCameraPoses(c, p, threads), std::bad_alloc);
    c.source = std::make_shared<ThrowingSource>(cap, 30, [] { throw 42; });
    EXPECT_THROW(EstimateCameraPoses(c, p, threads), int);
  }
}

TEST(OdometryParams, CheckNamesABadIterationList) {
  OdometryParams p;
  EXPECT_NO_THROW(p.Check());
  p.icp_iterations = {};
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p.icp_iterations = {7, 0, 7};
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p.icp_iterations = {1, 1, 1, 1, 1, 1, 1};
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p.icp_iterations = {3, 7};
  EXPECT_NO_THROW(p.Check());
}

}  // namespace
}  // namespace forsense3d
