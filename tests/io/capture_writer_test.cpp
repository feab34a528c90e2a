#include "forsense3d/io/capture_writer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../test_util.hpp"
#include "forsense3d/io/capture_folder.hpp"

namespace forsense3d {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

TEST(CaptureWriter, RoundTripsFramesTimestampsAndGravity) {
  TempDir tmp;
  const std::string dir = tmp / "cap";
  const CaptureInfo info = testing::WriteSmallCapture(dir);
  const Capture cap = OpenCapture(dir);
  EXPECT_EQ(cap.info.sensor, "test sensor");
  EXPECT_EQ(cap.info.depth, info.depth);
  EXPECT_DOUBLE_EQ(cap.info.depth_scale_m, 0.001);
  ASSERT_EQ(cap.frames.size(), 2u);
  EXPECT_EQ(cap.frames[0].name, "000000");
  EXPECT_EQ(cap.frames[1].name, "000001");
  ASSERT_TRUE(cap.frames[1].timestamp_s.has_value());
  EXPECT_NEAR(*cap.frames[1].timestamp_s, 0.033, 1e-9);
  // Frame gravity (normalised) overrides the capture's.
  GravitySource src;
  EXPECT_TRUE(cap.Gravity(1, &src)->isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_EQ(src, GravitySource::kFrame);
  EXPECT_TRUE(cap.Gravity(0, &src)->isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_EQ(src, GravitySource::kCapture);
  for (size_t i = 0; i < 2; ++i) {
    const DepthImage expected = testing::RampDepth(info.depth, i == 0 ? 0.0f : 0.5f);
    const DepthImage got = ReadDepthFrame(cap, i);
    ASSERT_EQ(got.depth_m.size(), expected.depth_m.size());
    for (size_t p = 0; p < got.depth_m.size(); ++p)
      ASSERT_NEAR(got.depth_m[p], expected.depth_m[p], 0.0005 + 1e-6) << "pixel " << p;
    EXPECT_EQ(got.at(3, 4), 0.0f);
  }
}

TEST(CaptureWriter, RoundTripsCameraPoses) {
  TempDir tmp;
  CaptureInfo info;
  info.depth = testing::SmallIntrinsics();
  info.depth_scale_m = 0.001;
  CaptureWriter w(tmp / "cap", info);
  const DepthImage a = testing::RampDepth(info.depth);
  CameraPoseInWorld pose;
  pose.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.position_m = Eigen::Vector3d(1.5, -2.0, 1.4);
  FrameToWrite f0{"000000", &a, 0.0, std::nullopt, pose};
  FrameToWrite f1{"000001", &a, 0.1, std::nullopt, std::nullopt};
  w.AddFrame(f0);
  w.AddFrame(f1);
  w.Commit();
  const Capture cap = OpenCapture(tmp / "cap");
  ASSERT_TRUE(cap.frames[0].world_from_camera.has_value());
  EXPECT_TRUE(cap.frames[0].world_from_camera->rotation.isApprox(pose.rotation, 1e-12));
  EXPECT_TRUE(cap.frames[0].world_from_camera->position_m.isApprox(pose.position_m, 1e-12));
  EXPECT_FALSE(cap.frames[1].world_from_camera.has_value());
  // A pose with some cells missing, or a quaternion that is not a rotation, is an error.
  std::ofstream(tmp / "cap/frames.csv")
      << "frame,world_from_camera_tx,world_from_camera_ty,world_from_camera_tz,"
         "world_from_camera_qw,world_from_camera_qx,world_from_camera_qy,world_from_camera_qz\n"
         "000000,1,2,3,1,0,0,\n";
  EXPECT_THROW(OpenCapture(tmp / "cap"), CaptureError);
  std::ofstream(tmp / "cap/frames.csv")
      << "frame,world_from_camera_tx,world_from_camera_ty,world_from_camera_tz,"
         "world_from_camera_qw,world_from_camera_qx,world_from_camera_qy,world_from_camera_qz\n"
         "000000,1,2,3,2,0,0,0\n";
  EXPECT_THROW(OpenCapture(tmp / "cap"), CaptureError);
}

TEST(CaptureWriter, LeavesNothingBehindWithoutCommit) {
  TempDir tmp;
  const std::string dir = tmp / "cap";
  {
    CaptureWriter w(dir, CaptureInfo{"s", testing::SmallIntrinsics(), 0.001, {}, {}});
    const DepthImage a = testing::RampDepth(testing::SmallIntrinsics());
    w.AddFrame({"000000", &a, {}, {}});
  }
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_TRUE(fs::is_empty(tmp.str()));
}

TEST(CaptureWriter, RefusesToOverwriteUnlessAsked) {
  TempDir tmp;
  const std::string dir = tmp / "cap";
  testing::WriteSmallCapture(dir);
  EXPECT_THROW(CaptureWriter(dir, CaptureInfo{"s", testing::SmallIntrinsics(), 0.001, {}, {}}),
               std::runtime_error);
  EXPECT_NO_THROW(testing::WriteSmallCapture(dir));  // overwrite = true
}

TEST(CaptureWriter, DepthBeyondSixteenBitsBecomesNoData) {
  TempDir tmp;
  CaptureInfo info{"s", testing::SmallIntrinsics(), 0.0001, {}, {}};
  DepthImage d(64, 48, 1.0f);
  d.at(0, 0) = 7.0f;  // 70000 units: does not fit
  CaptureWriter w(tmp / "cap", info);
  w.AddFrame({"a", &d, {}, {}});
  w.Commit();
  const DepthImage got = ReadDepthFrame(OpenCapture(tmp / "cap"), 0);
  EXPECT_EQ(got.at(0, 0), 0.0f);
  EXPECT_NEAR(got.at(1, 0), 1.0f, 1e-6);
}

TEST(CaptureWriter, RoundTripsColourFrames) {
  testing::TempDir tmp;
  CaptureInfo info{
      "s", testing::SmallIntrinsics(), 0.001, Intrinsics{32, 24, 25, 25, 15.5, 11.5}, {}};
  RgbImage img(32, 24);
  for (int v = 0; v < 24; ++v)
    for (int u = 0; u < 32; ++u) {
      uint8_t* p = img.at(u, v);
      p[0] = static_cast<uint8_t>(u * 8);
      p[1] = static_cast<uint8_t>(v * 10);
      p[2] = 200;
    }
  {
    CaptureWriter w(tmp / "cap", info);
    const DepthImage d = testing::RampDepth(info.depth);
    w.AddFrame({"000000", &d, {}, {}});
    w.AddRgbFrame("000000", img);
    EXPECT_THROW(w.AddRgbFrame("000001", RgbImage(10, 10)), std::invalid_argument);
    w.Commit();
  }
  const Capture cap = OpenCapture(tmp / "cap");
  ASSERT_FALSE(cap.frames[0].rgb_path.empty());
  const RgbImage back = ReadRgbFrame(cap, 0);
  EXPECT_EQ(back.rgb, img.rgb);  // PNG is lossless, channel order kept
}

TEST(CaptureWriter, WritesDepthBelowTheSaturatedCodeAndTheStatedRange) {
  TempDir tmp;
  CaptureInfo info;
  info.depth.width_px = 64;
  info.depth.height_px = 48;
  info.depth.fx_px = info.depth.fy_px = 50.0;
  info.depth.cx_px = 32.0;
  info.depth.cy_px = 24.0;
  info.max_range_m = 6.0;
  DepthImage depth(64, 48);
  for (float& z : depth.depth_m) z = 2.0f;
  depth.at(1, 1) = 65.535f;  // the saturated code's depth: not written
  {
    CaptureWriter w(tmp / "cap", info, false);
    w.AddFrame({"000000", &depth});
    w.Commit();
  }
  const Capture cap = OpenCapture(tmp / "cap");
  EXPECT_EQ(cap.info.max_range_m, 6.0);
  const DepthImage back = ReadDepthFrame(cap, 0);
  EXPECT_FALSE(back.valid(1, 1));
  EXPECT_FLOAT_EQ(back.at(2, 2), 2.0f);
}

}  // namespace
}  // namespace forsense3d
