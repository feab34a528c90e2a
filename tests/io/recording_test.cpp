#include "forsense3d/io/recording.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../test_util.hpp"
#include "forsense3d/core/colour_registration.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/capture_writer.hpp"
#include "forsense3d/io/ros1_bag.hpp"
#include "forsense3d/io/ros1_bag_writer.hpp"
#include "forsense3d/io/ros_message_encoders.hpp"

namespace forsense3d {
namespace {

constexpr uint32_t kW = 64, kH = 48;

RosImage Depth16(uint16_t base, const std::string& encoding = "16UC1") {
  RosImage im;
  im.width = kW;
  im.height = kH;
  im.encoding = encoding;
  im.step = 2 * kW;
  im.data.resize(static_cast<size_t>(im.step) * kH);
  for (uint32_t i = 0; i < kW * kH; ++i) {
    const uint16_t v = static_cast<uint16_t>(base + i % 50);
    std::memcpy(im.data.data() + 2 * i, &v, 2);
  }
  return im;
}

RosCameraInfo Info(uint32_t w = kW, uint32_t h = kH) {
  RosCameraInfo c;
  c.width = w;
  c.height = h;
  c.k = {50, 0, 32, 0, 51, 24, 0, 0, 1};
  return c;
}

uint64_t FrameTime(int i) { return 2000000000ull + static_cast<uint64_t>(i) * 33333333ull; }

/// The SDK layout on device 1, sensor 2; accelerometer on sensor 3, level camera rolled a little.
void WriteSdk(const std::string& path, int frames, bool with_info = true) {
  Ros1BagWriterParams p;
  p.chunk_threshold_bytes = 4096;
  Ros1BagWriter w(path, p);
  w.WriteFloat32("/device_1/sensor_2/option/Depth Units/value", 1000, 0.0001f);
  if (with_info) w.WriteCameraInfo("/device_1/sensor_2/Depth_0/info/camera_info", 1000, Info());
  for (int i = 0; i < frames; ++i) {
    for (int k = -2; k <= 2; ++k) {  // 150 Hz around each frame
      RosImu imu;
      imu.linear_acceleration = Eigen::Vector3d(1.0, -9.7, 0.0);
      w.WriteImu("/device_1/sensor_3/Accel_0/imu/data", FrameTime(i) + k * 6666666, imu);
    }
    w.WriteImage("/device_1/sensor_2/Depth_0/image/data",
                 FrameTime(i),
                 Depth16(static_cast<uint16_t>(20000 + i), "mono16"));
  }
  w.Close();
}

TEST(Recording, TheSdkLayoutOpensAsACapture) {
  testing::TempDir tmp;
  WriteSdk(tmp / "sdk.bag", 5);
  EXPECT_EQ(DetectRecordingFormat(tmp / "sdk.bag"), RecordingFormat::kRos1Bag);
  const Capture cap = OpenRecording(tmp / "sdk.bag");
  EXPECT_EQ(FormatDescription(cap), "ROS 1 bag");
  ASSERT_EQ(cap.frames.size(), 5u);
  EXPECT_TRUE(cap.warnings.empty()) << cap.warnings.front();
  EXPECT_EQ(cap.frames[3].name, "000003");
  EXPECT_EQ(cap.info.depth.width_px, 64);
  EXPECT_DOUBLE_EQ(cap.info.depth.fy_px, 51.0);
  EXPECT_NEAR(cap.info.depth_scale_m, 0.0001, 1e-9);  // the SDK's Depth Units option
  EXPECT_TRUE(cap.info.sensor.empty());
  ASSERT_TRUE(cap.frames[2].timestamp_s);
  EXPECT_NEAR(*cap.frames[2].timestamp_s, FrameTime(2) * 1e-9, 1e-9);
  // Gravity: minus the accelerometer's mean near the frame, in the depth camera's axes.
  ASSERT_TRUE(cap.Gravity(0));
  EXPECT_TRUE(cap.Gravity(0)->isApprox(-Eigen::Vector3d(1.0, -9.7, 0.0).normalized(), 1e-9));
  const DepthImage d = ReadDepthFrame(cap, 4);
  EXPECT_FLOAT_EQ(d.at(0, 0), static_cast<float>(20004) * 0.0001f);
  EXPECT_FLOAT_EQ(d.at(3, 0), static_cast<float>(20007) * 0.0001f);
  bool listed = false;
  for (const std::string& s : cap.streams)
    listed |= s.find("Depth_0/image/data") != std::string::npos;
  EXPECT_TRUE(listed);
}

TEST(Recording, CameraPosesAreInterpolatedToTheFrames) {
  testing::TempDir tmp;
  {
    Ros1BagWriter w(tmp / "posed.bag");
    w.WriteCameraInfo("/device_0/sensor_0/Depth_0/info/camera_info", 1000, Info());
    // Poses at 10 Hz half-way between the frames; the camera walks along x and turns about z.
    for (int k = 0; k < 6; ++k) {
      RosPose p;
      p.header.stamp_ns = FrameTime(0) + static_cast<uint64_t>(k) * 100000000ull - 50000000ull;
      p.position_m = Eigen::Vector3d(0.1 * k, 0.0, 1.4);
      const double half = 0.5 * 0.02 * k;
      p.orientation_xyzw = Eigen::Vector4d(0.0, 0.0, std::sin(half), std::cos(half));
      w.WritePose("/slam/pose", p.header.stamp_ns, p);
    }
    for (int i = 0; i < 3; ++i)
      w.WriteImage("/device_0/sensor_0/Depth_0/image/data",
                   FrameTime(0) + static_cast<uint64_t>(i) * 100000000ull,
                   Depth16(1000));
    // A frame 0.5 s after the last pose has none.
    w.WriteImage(
        "/device_0/sensor_0/Depth_0/image/data", FrameTime(0) + 1000000000ull, Depth16(1000));
    w.Close();
  }
  const Capture cap = OpenRecording(tmp / "posed.bag");
  ASSERT_EQ(cap.frames.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(cap.frames[i].world_from_camera) << i;
    const CameraPoseInWorld& p = *cap.frames[i].world_from_camera;
    EXPECT_NEAR(p.position_m.x(), 0.1 * i + 0.05, 1e-9);  // half-way between two poses
    const double yaw = std::atan2(p.rotation(1, 0), p.rotation(0, 0));
    EXPECT_NEAR(yaw, 0.02 * i + 0.01, 1e-9);
  }
  EXPECT_FALSE(cap.frames[3].world_from_camera);
  bool listed = false;
  for (const std::string& s : cap.streams)
    listed |=
        s.find("camera poses: /slam/pose (6 poses; 3 of 4 frames posed)") != std::string::npos;
  EXPECT_TRUE(listed);
}

TEST(Recording, RealsenseRosLayoutsWithAndWithoutAlignedColour) {
  testing::TempDir tmp;
  {
    Ros1BagWriter w(tmp / "ros.bag");
    for (int i = 0; i < 3; ++i) {
      w.WriteCameraInfo("/camera/depth/camera_info", FrameTime(i), Info());
      w.WriteImage("/camera/depth/image_rect_raw", FrameTime(i), Depth16(1500));
      RosImu imu;
      imu.linear_acceleration = Eigen::Vector3d(0.0, 0.0, 9.8);  // looking straight down
      w.WriteImu("/camera/accel/sample", FrameTime(i) + 1000, imu);
    }
    w.Close();
  }
  Capture cap = OpenRecording(tmp / "ros.bag");
  ASSERT_EQ(cap.frames.size(), 3u);
  EXPECT_DOUBLE_EQ(cap.info.depth_scale_m, 0.001);  // 16UC1 millimetres
  EXPECT_FLOAT_EQ(ReadDepthFrame(cap, 0).at(0, 0), 1.5f);
  EXPECT_TRUE(cap.Gravity(1)->isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_FALSE(cap.info.rgb);
  {
    Ros1BagWriter w(tmp / "aligned.bag");
    for (int i = 0; i < 2; ++i) {
      w.WriteCameraInfo("/cam/aligned_depth_to_color/camera_info", FrameTime(i), Info());
      w.WriteImage("/cam/aligned_depth_to_color/image_raw", FrameTime(i), Depth16(900));
      w.WriteCameraInfo("/cam/color/camera_info", FrameTime(i), Info());
      RosImage c;
      c.width = kW;
      c.height = kH;
      c.encoding = "rgb8";
      c.step = 3 * kW;
      c.data.assign(static_cast<size_t>(c.step) * kH, static_cast<uint8_t>(40 + i));
      w.WriteImage("/cam/color/image_raw", FrameTime(i) + 5000000, c);
    }
    w.Close();
  }
  cap = OpenRecording(tmp / "aligned.bag");
  ASSERT_EQ(cap.frames.size(), 2u);
  ASSERT_TRUE(cap.info.rgb);
  EXPECT_FALSE(cap.frames[1].rgb_path.empty());
  EXPECT_EQ(ReadRgbFrame(cap, 1).at(5, 5)[1], 41);
  EXPECT_FALSE(cap.Gravity(0));  // no accelerometer
}

// The real RealSense SDK recording (../shared/data/real/realsense-sdk, a D435's bag from the
// SDK's own test resources): its device records, and its colour stream registered into the
// depth view by the streams' extrinsics.
TEST(Recording, TheRealSdkBagNamesItsDeviceAndRegistersItsColour) {
  const std::string real = std::string(FORSENSE3D_SOURCE_DIR) +
                           "/../shared/data/real/realsense-sdk/single_depth_color_640x480.bag";
  if (!std::filesystem::exists(real)) GTEST_SKIP() << "the real bag is not at " << real;
  // Its one colour image is 54 ms from the nearer depth frame: by default no frame takes it,
  // and that is said.
  const Capture strict = OpenRecording(real);
  for (const FrameInfo& f : strict.frames) EXPECT_TRUE(f.rgb_path.empty());
  bool said = false;
  for (const std::string& w : strict.warnings)
    said |= w.find("nearest is 54 ms") != std::string::npos;
  EXPECT_TRUE(said);
  RecordingOptions options;
  options.colour_within_s = 0.1;
  const Capture cap = OpenRecording(real, options);
  EXPECT_EQ(cap.info.sensor, "Intel RealSense D435");
  EXPECT_EQ(cap.info.device.name, "Intel RealSense D435");
  EXPECT_EQ(cap.info.device.serial_number, "728612070259");
  EXPECT_EQ(cap.info.device.firmware_version, "05.09.14.00");
  EXPECT_GE(cap.info.device.records.size(), 3u);
  ASSERT_TRUE(cap.info.rgb);
  EXPECT_TRUE(*cap.info.rgb == cap.info.depth);  // drawn in the depth view
  ASSERT_EQ(cap.frames.size(), 2u);
  int with_rgb = 0;
  for (const FrameInfo& f : cap.frames) with_rgb += !f.rgb_path.empty();
  EXPECT_EQ(with_rgb, 1);  // the first depth frame; the second is 114 ms from it
  std::string colour_line;
  for (const std::string& l : cap.streams)
    if (l.rfind("colour: ", 0) == 0) colour_line = l;
  EXPECT_NE(colour_line.find("Color_0/image/data"), std::string::npos) << colour_line;
  EXPECT_NE(colour_line.find("registered into the depth view"), std::string::npos) << colour_line;
  for (size_t i = 0; i < cap.frames.size(); ++i) {
    if (cap.frames[i].rgb_path.empty()) continue;
    const RgbImage rgb = ReadRgbFrame(cap, i);
    const DepthImage depth = ReadDepthFrame(cap, i);
    ASSERT_EQ(rgb.width_px, 640);
    ASSERT_EQ(rgb.height_px, 480);
    // The colour camera's field of view (fx 613 px at 640 wide) is narrower than the depth's
    // (fx 390): the middle of the depth view is coloured, about 42% of it, its corners are not;
    // no pixel without depth is.
    int with_depth = 0, coloured = 0, coloured_without_depth = 0;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const uint8_t* c = rgb.at(u, v);
        const bool any = c[0] || c[1] || c[2];
        if (depth.valid(u, v)) {
          ++with_depth;
          coloured += any;
        } else {
          coloured_without_depth += any;
        }
      }
    EXPECT_GT(coloured, 0.35 * with_depth) << coloured << " of " << with_depth;
    EXPECT_LT(coloured, 0.6 * with_depth) << coloured << " of " << with_depth;
    EXPECT_EQ(coloured_without_depth, 0);
    auto any = [&](int u, int v) { return rgb.at(u, v)[0] || rgb.at(u, v)[1] || rgb.at(u, v)[2]; };
    int middle = 0;
    for (int v = 220; v < 260; ++v)
      for (int u = 300; u < 340; ++u) middle += any(u, v) || !depth.valid(u, v);
    EXPECT_GT(middle, 0.95 * 40 * 40);
    for (int v : {2, 477})
      for (int u : {2, 637}) EXPECT_FALSE(any(u, v)) << u << "," << v;
  }
}

// A capture whose colour camera sees from 3 cm beside the depth camera, written by the
// project's bag writer with those extrinsics: read back registered into the depth view, as
// RegisterColourToDepth draws it; with identity extrinsics the colour is used as it is. The
// capture's sensor text is the bag's device name.
TEST(Recording, OurBagsCarryTheColourItsExtrinsicsAndTheDeviceName) {
  testing::TempDir tmp;
  Intrinsics dk;
  dk.width_px = kW, dk.height_px = kH, dk.fx_px = dk.fy_px = 50.0, dk.cx_px = 31.5, dk.cy_px = 23.5;
  CaptureInfo info;
  info.sensor = "a test camera";
  info.depth = dk;
  info.rgb = dk;
  DepthImage depth(kW, kH, 2.0f);
  for (int v = 15; v < 33; ++v)
    for (int u = 25; u < 40; ++u) depth.at(u, v) = 1.0f;
  depth.at(3, 3) = 0.0f;
  RgbImage colour(kW, kH);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      uint8_t* c = colour.at(u, v);
      c[0] = static_cast<uint8_t>(4 * u), c[1] = static_cast<uint8_t>(5 * v), c[2] = 200;
    }
  {
    CaptureWriter w(tmp / "cap", info);
    FrameToWrite f;
    f.name = "000000";
    f.depth = &depth;
    f.timestamp_s = 1.5;
    w.AddFrame(f);
    w.AddRgbFrame("000000", colour);
    w.Commit();
  }
  const Capture folder = OpenCapture(tmp / "cap");
  Eigen::Isometry3d colour_from_depth = Eigen::Isometry3d::Identity();
  colour_from_depth.translation() = Eigen::Vector3d(-0.03, 0.0, 0.0);
  colour_from_depth.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (const bool beside : {true, false}) {
    const std::string bag = tmp / (beside ? "beside.bag" : "same.bag");
    {
      Ros1BagWriter w(bag);
      CaptureAsBagParams params;
      if (beside) params.colour_from_depth = colour_from_depth;
      const BagFromCapture r = WriteCaptureAsBag(folder, w, {}, params);
      EXPECT_EQ(r.colour_frames, 1);
      w.Close();
    }
    const Capture cap = OpenRecording(bag);
    EXPECT_EQ(cap.info.sensor, "a test camera");
    EXPECT_EQ(cap.info.device.name, "a test camera");
    EXPECT_TRUE(cap.info.device.serial_number.empty());
    ASSERT_TRUE(cap.info.rgb);
    ASSERT_FALSE(cap.frames[0].rgb_path.empty());
    const RgbImage back = ReadRgbFrame(cap, 0);
    if (beside) {
      const ColourRegistrationResult expected =
          RegisterColourToDepth(ReadDepthFrame(folder, 0), dk, colour, dk, colour_from_depth);
      EXPECT_GT(expected.occluded_px, 0);
      EXPECT_EQ(back.rgb, expected.rgb.rgb);
    } else {
      EXPECT_EQ(back.rgb, colour.rgb);  // the same view: as written
    }
  }
}

TEST(Recording, WhatABagLacksOrCarriesWronglyIsSaid) {
  testing::TempDir tmp;
  // No camera info: the intrinsics are unknown, and the error names the topic it looked on.
  WriteSdk(tmp / "noinfo.bag", 2, false);
  try {
    OpenRecording(tmp / "noinfo.bag");
    ADD_FAILURE();
  } catch (const CaptureError& e) {
    EXPECT_NE(e.problem().find("/device_1/sensor_2/Depth_0/info/camera_info"), std::string::npos)
        << e.problem();
  }
  // A message of another type on the depth topic is reported and skipped.
  {
    Ros1BagWriter w(tmp / "mixed.bag");
    w.WriteCameraInfo("/camera/depth/camera_info", 1, Info());
    w.WriteImage("/camera/depth/image_rect_raw", FrameTime(0), Depth16(1000));
    w.WriteFloat32("/camera/depth/image_rect_raw", FrameTime(1), 3.0f);
    w.WriteImage("/camera/depth/image_rect_raw", FrameTime(2), Depth16(1000));
    w.Close();
  }
  // (Debian's writer files it under the topic's first connection, as a sensor_msgs/Image: the
  // frame fails to decode, with the bag message and byte named, and the others are read.)
  const Capture mixed = OpenRecording(tmp / "mixed.bag");
  ASSERT_EQ(mixed.frames.size(), 3u);
  EXPECT_NO_THROW(ReadDepthFrame(mixed, 0));
  EXPECT_NO_THROW(ReadDepthFrame(mixed, 2));
  try {
    ReadDepthFrame(mixed, 1);
    ADD_FAILURE();
  } catch (const CaptureError& e) {
    EXPECT_EQ(e.file(), tmp / "mixed.bag");
    EXPECT_NE(e.problem().find("depth frame 000001 (bag message"), std::string::npos)
        << e.problem();
    EXPECT_NE(e.problem().find("sensor_msgs/Image"), std::string::npos) << e.problem();
  }
  // A depth image of another size than the camera info says: that frame's error.
  {
    Ros1BagWriter w(tmp / "size.bag");
    w.WriteCameraInfo("/camera/depth/camera_info", 1, Info(80, 60));
    w.WriteImage("/camera/depth/image_rect_raw", FrameTime(0), Depth16(1000));
    w.Close();
  }
  const Capture sized = OpenRecording(tmp / "size.bag");
  try {
    ReadDepthFrame(sized, 0);
    ADD_FAILURE();
  } catch (const CaptureError& e) {
    EXPECT_NE(e.problem().find("camera info says 80 x 60"), std::string::npos) << e.problem();
  }
  // No depth stream at all: the topics it has are listed.
  {
    Ros1BagWriter w(tmp / "none.bag");
    w.WriteFloat32("/battery", 1, 3.7f);
    w.Close();
  }
  try {
    OpenRecording(tmp / "none.bag");
    ADD_FAILURE();
  } catch (const CaptureError& e) {
    EXPECT_NE(e.problem().find("/battery (std_msgs/Float32)"), std::string::npos) << e.problem();
  }
}

TEST(Recording, ATruncatedBagStillGivesTheFramesBeforeTheDamage) {
  testing::TempDir tmp;
  WriteSdk(tmp / "full.bag", 8);
  std::ifstream in(tmp / "full.bag", std::ios::binary);
  std::vector<char> b(std::istreambuf_iterator<char>(in), {});
  const Ros1Bag whole = Ros1Bag::Open(tmp / "full.bag");
  // Cut in the middle of the sixth chunk.
  const BagChunk& c = whole.index().chunks.at(5);
  std::ofstream(tmp / "cut.bag", std::ios::binary)
      .write(b.data(), static_cast<std::streamsize>(c.data_offset + c.data_size / 2));
  const Capture cap = OpenRecording(tmp / "cut.bag");
  ASSERT_FALSE(cap.warnings.empty());
  EXPECT_NE(cap.warnings[0].find("damaged at byte"), std::string::npos) << cap.warnings[0];
  // What is kept and what is lost.
  EXPECT_NE(cap.warnings[0].find("in 5 whole chunks) are read; the last "), std::string::npos)
      << cap.warnings[0];
  EXPECT_NE(cap.warnings[0].find("% of the file) are lost"), std::string::npos) << cap.warnings[0];
  EXPECT_GE(cap.frames.size(), 3u);
  EXPECT_LT(cap.frames.size(), 8u);
  for (size_t i = 0; i < cap.frames.size(); ++i) EXPECT_NO_THROW(ReadDepthFrame(cap, i));
  // The bounds come from the options: the decompressed bytes and the messages listed.
  RecordingOptions o;
  o.max_messages = whole.index().messages.size() / 2;
  const Capture few = OpenRecording(tmp / "full.bag", o);
  ASSERT_FALSE(few.warnings.empty());
  EXPECT_NE(few.warnings[0].find("more than " + std::to_string(o.max_messages) + " messages"),
            std::string::npos)
      << few.warnings[0];
  EXPECT_LT(few.frames.size(), 8u);
  o = {};
  o.max_decompressed_bytes = 1;
  EXPECT_THROW(OpenRecording(tmp / "full.bag", o), CaptureError);  // not even the camera info
}

TEST(Recording, FramesArePickedByRangeAndStep) {
  testing::TempDir tmp;
  WriteSdk(tmp / "sdk.bag", 10);
  RecordingOptions o;
  ParseFrameRange("2:9", &o);
  o.every = 3;
  const Capture cap = OpenRecording(tmp / "sdk.bag", o);
  ASSERT_EQ(cap.frames.size(), 3u);
  EXPECT_EQ(cap.frames[0].name, "000002");
  EXPECT_EQ(cap.frames[2].name, "000008");
  EXPECT_FLOAT_EQ(ReadDepthFrame(cap, 1).at(0, 0), static_cast<float>(20005) * 0.0001f);
  RecordingOptions r;
  ParseFrameRange(":4", &r);
  EXPECT_EQ(r.first_frame, 0);
  EXPECT_EQ(r.end_frame, 4);
  ParseFrameRange("7:", &r);
  EXPECT_EQ(r.first_frame, 7);
  EXPECT_EQ(r.end_frame, -1);
  EXPECT_THROW(ParseFrameRange("5", &r), std::invalid_argument);
  EXPECT_THROW(ParseFrameRange("5:3", &r), std::invalid_argument);
  EXPECT_THROW(ParseFrameRange("a:3", &r), std::invalid_argument);
  RecordingOptions beyond;
  beyond.first_frame = 50;
  EXPECT_THROW(OpenRecording(tmp / "sdk.bag", beyond), CaptureError);
  // A capture folder is picked from the same way.
  testing::WriteSmallCapture(tmp / "cap");
  RecordingOptions second;
  second.first_frame = 1;
  const Capture folder = OpenRecording(tmp / "cap", second);
  EXPECT_EQ(FormatDescription(folder), "capture");
  EXPECT_EQ(folder.frames.size(), 1u);
  EXPECT_EQ(folder.frames[0].name, OpenCapture(tmp / "cap").frames[1].name);
}

TEST(Recording, FormatsAreDetectedOrNamed) {
  testing::TempDir tmp;
  std::ofstream(tmp / "notes.txt") << "hello";
  EXPECT_THROW(DetectRecordingFormat(tmp / "notes.txt"), CaptureError);
  EXPECT_THROW(DetectRecordingFormat(tmp / "missing"), CaptureError);
  std::filesystem::create_directories(tmp / "empty");
  EXPECT_EQ(DetectRecordingFormat(tmp / "empty"), RecordingFormat::kCapture);
  try {
    OpenRecording(tmp / "empty");
    ADD_FAILURE();
  } catch (const CaptureError& e) {
    EXPECT_NE(e.problem().find("not a forsense3d capture folder"), std::string::npos);
  }
  EXPECT_EQ(ParseRecordingFormat("bag"), RecordingFormat::kRos1Bag);
  EXPECT_EQ(ParseRecordingFormat("rosbag2"), RecordingFormat::kRosbag2);
  EXPECT_EQ(ParseRecordingFormat("mcap"), RecordingFormat::kMcap);
  EXPECT_THROW(ParseRecordingFormat("avi"), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d

namespace forsense3d {
namespace {

void WritePng16(const std::string& path, int w, int h, uint16_t value) {
  cv::Mat m(h, w, CV_16UC1, cv::Scalar(value));
  m.at<uint16_t>(0, 0) = 0;
  ASSERT_TRUE(cv::imwrite(path, m));
}

void WriteFakeMp4(const std::string& path, int w, int h) {
  // ftyp, then moov > trak > tkhd (version 0) with the track's width and height (16.16).
  auto be32 = [](std::string& s, uint32_t v) {
    for (int i = 3; i >= 0; --i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  std::string tkhd_body(84, '\0');
  tkhd_body[76] = static_cast<char>(w >> 8), tkhd_body[77] = static_cast<char>(w & 0xff);
  tkhd_body[80] = static_cast<char>(h >> 8), tkhd_body[81] = static_cast<char>(h & 0xff);
  std::string tkhd, trak, moov, file;
  be32(tkhd, 8 + 84), tkhd += "tkhd", tkhd += tkhd_body;
  be32(trak, 8 + static_cast<uint32_t>(tkhd.size())), trak += "trak", trak += tkhd;
  be32(moov, 8 + static_cast<uint32_t>(trak.size())), moov += "moov", moov += trak;
  be32(file, 16), file += "ftypisom", file += std::string(4, '\0');
  file += moov;
  std::ofstream(path, std::ios::binary) << file;
}

TEST(Recording, StrayScannerFolders) {
  testing::TempDir tmp;
  const std::string dir = tmp / "stray";
  std::filesystem::create_directories(dir + "/depth");
  std::filesystem::create_directories(dir + "/confidence");
  // A 32x24 depth map for a 240x180 colour camera (scale 2/15).
  for (int i = 0; i < 3; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d", i);
    WritePng16(dir + "/depth/" + name + ".png", 32, 24, static_cast<uint16_t>(1500 + i));
    cv::Mat c(24, 32, CV_8UC1, cv::Scalar(2));
    c.at<uint8_t>(5, 5) = 0;  // low confidence
    c.at<uint8_t>(6, 6) = 1;  // medium
    ASSERT_TRUE(cv::imwrite(dir + "/confidence/" + name + ".png", c));
  }
  std::ofstream(dir + "/camera_matrix.csv") << "210.0,0.0,119.5\n0.0,211.0,89.5\n0.0,0.0,1.0\n";
  // The camera turned 90 degrees about the world's up axis (y): it looks along world -x.
  const double r = std::sqrt(0.5);
  std::ofstream(dir + "/odometry.csv")
      << "timestamp, frame, x, y, z, qx, qy, qz, qw\n"
      << "10.5, 000000, 1.0, 2.0, 3.0, 0.0, " << r << ", 0.0, " << r << "\n"
      << "10.6, 000001, nan, nan, nan, nan, nan, nan, nan\n"
      << "10.7, 000002, 0, 0, 0, 0, 0, 0, 1\n"
      << "10.8, 000003, 0, 0, 0, 0, 0, 0, 1\n";
  WriteFakeMp4(dir + "/rgb.mp4", 240, 180);
  // The phone held upright in portrait (gravity along the device's -y, 9.81 m/s^2), around
  // frame 000001, which has no pose.
  std::ofstream(dir + "/imu.csv") << "timestamp, a_x, a_y, a_z, alpha_x, alpha_y, alpha_z\n"
                                  << "10.58, 0.0, -9.81, 0.1, 0, 0, 0\n"
                                  << "10.62, 0.0, -9.81, -0.1, 0, 0, 0\n"
                                  << "11.50, 9.81, 0.0, 0.0, 0, 0, 0\n";
  EXPECT_EQ(DetectRecordingFormat(dir), RecordingFormat::kStrayScanner);
  Capture cap = OpenRecording(dir);
  ASSERT_EQ(cap.frames.size(), 3u);
  EXPECT_EQ(cap.info.depth.width_px, 32);
  EXPECT_NEAR(cap.info.depth.fx_px, 210.0 * 32 / 240, 1e-9);
  EXPECT_NEAR(cap.info.depth.cx_px, (119.5 + 0.5) * 32 / 240 - 0.5, 1e-9);  // 15.5: the centre
  // One odometry row without its depth frame (000003), one pose of nan (000001).
  ASSERT_EQ(cap.warnings.size(), 2u);
  EXPECT_NE(cap.warnings[0].find("frame 000003"), std::string::npos) << cap.warnings[0];
  EXPECT_FALSE(cap.frames[1].world_from_camera);
  // Its gravity from imu.csv: in portrait, the sensor image's +x points down.
  ASSERT_TRUE(cap.frames[1].gravity_in_camera);
  EXPECT_TRUE(cap.frames[1].gravity_in_camera->isApprox(Eigen::Vector3d(1, 0, 0), 1e-9));
  ASSERT_TRUE(cap.frames[0].world_from_camera);
  EXPECT_TRUE(cap.frames[0].world_from_camera->position_m.isApprox(Eigen::Vector3d(1, 2, 3)));
  // Our camera's forward (z) is ARKit's -z: turned 90 degrees about y, it is world -x.
  EXPECT_TRUE((cap.frames[0].world_from_camera->rotation * Eigen::Vector3d::UnitZ())
                  .isApprox(Eigen::Vector3d(-1, 0, 0), 1e-9));
  // Held level, gravity points down the image (+y in the camera).
  EXPECT_TRUE(cap.frames[2].gravity_in_camera->isApprox(Eigen::Vector3d(0, 1, 0), 1e-9));
  EXPECT_NEAR(*cap.frames[0].timestamp_s, 10.5, 1e-12);
  const DepthImage d = ReadDepthFrame(cap, 2);
  EXPECT_FLOAT_EQ(d.at(10, 10), 1.502f);
  EXPECT_EQ(d.at(5, 5), 0.0f);          // low confidence dropped
  EXPECT_FLOAT_EQ(d.at(6, 6), 1.502f);  // medium kept
  RecordingOptions keep;
  keep.keep_low_confidence = true;
  EXPECT_FLOAT_EQ(ReadDepthFrame(OpenRecording(dir, keep), 2).at(5, 5), 1.502f);
  // Per-frame intrinsics in newer versions win over camera_matrix.csv.
  std::ofstream(dir + "/odometry.csv") << "timestamp,frame,x,y,z,qx,qy,qz,qw,fx,fy,cx,cy\n"
                                       << "1,0,0,0,0,0,0,0,1,300,300,119.5,89.5\n";
  cap = OpenRecording(dir);
  EXPECT_NEAR(cap.info.depth.fx_px, 40.0, 1e-9);
  // Without rgb.mp4 the colour size is taken from the principal point, with a warning.
  std::filesystem::remove(dir + "/rgb.mp4");
  cap = OpenRecording(dir);
  EXPECT_NEAR(cap.info.depth.fx_px, 300.0 * 32 / 239.0, 1e-9);
  bool said = false;
  for (const std::string& w : cap.warnings) said |= w.find("no rgb.mp4") != std::string::npos;
  EXPECT_TRUE(said);
  // A corrupt depth PNG: that frame's error names the file.
  std::ofstream(dir + "/depth/000001.png") << "not a png";
  try {
    ReadDepthFrame(cap, 1);
    ADD_FAILURE();
  } catch (const CaptureError& e) {
    EXPECT_EQ(e.file(), dir + "/depth/000001.png");
  }
  EXPECT_NO_THROW(ReadDepthFrame(cap, 2));
  // A negative or huge frame number is an error naming the row, not some other frame.
  for (const char* frame : {"-1", "1e300", "4294967296123", "2.5"}) {
    std::ofstream(dir + "/odometry.csv") << "timestamp,frame,x,y,z,qx,qy,qz,qw,fx,fy,cx,cy\n"
                                         << "1," << frame << ",0,0,0,0,0,0,1,300,300,119.5,89.5\n";
    try {
      OpenRecording(dir);
      ADD_FAILURE() << frame;
    } catch (const CaptureError& e) {
      EXPECT_NE(std::string(e.what()).find("row 2: frame"), std::string::npos) << e.what();
    }
  }
}

TEST(Recording, StrayScannerNpyDepth) {
  testing::TempDir tmp;
  const std::string dir = tmp / "old";
  std::filesystem::create_directories(dir + "/depth");
  std::ofstream(dir + "/camera_matrix.csv") << "20,0,3.5\n0,20,2.5\n0,0,1\n";
  // An .npy of 3 rows x 4 columns of uint16 millimetres.
  std::string header = "{'descr': '<u2', 'fortran_order': False, 'shape': (3, 4), }";
  header += std::string((64 - (10 + header.size() + 1) % 64) % 64, ' ') + "\n";
  std::string npy = std::string("\x93NUMPY\x01\x00", 8);
  npy.push_back(static_cast<char>(header.size() & 0xff));
  npy.push_back(static_cast<char>(header.size() >> 8));
  npy += header;
  for (int i = 0; i < 12; ++i) {
    const uint16_t v = static_cast<uint16_t>(2000 + i);
    npy.append(reinterpret_cast<const char*>(&v), 2);
  }
  std::ofstream(dir + "/depth/000000.npy", std::ios::binary) << npy;
  const Capture cap = OpenRecording(dir);
  const DepthImage d = ReadDepthFrame(cap, 0);
  ASSERT_EQ(d.width_px, 4);
  EXPECT_FLOAT_EQ(d.at(1, 2), 2.009f);
  // Truncated: an error naming the file, not a read past its end.
  std::ofstream(dir + "/depth/000000.npy", std::ios::binary) << npy.substr(0, npy.size() - 5);
  EXPECT_THROW(ReadDepthFrame(cap, 0), CaptureError);
}

TEST(Recording, TumFolders) {
  testing::TempDir tmp;
  const std::string dir = tmp / "tum";
  std::filesystem::create_directories(dir + "/depth");
  std::ofstream depth(dir + "/depth.txt");
  depth << "# depth maps\n# file: 'rgbd_dataset'\n# timestamp filename\n";
  for (int i = 0; i < 3; ++i) {
    const std::string name = "depth/" + std::to_string(100 + i) + ".5.png";
    WritePng16(dir + "/" + name, 20, 15, static_cast<uint16_t>(7500 + i));  // 1.5 m
    depth << (100 + i) << ".5 " << name << "\n";
  }
  depth.close();
  std::ofstream(dir + "/calibration.txt") << "525.0 525.0 319.5 239.5\n";
  std::ofstream(dir + "/groundtruth.txt") << "# timestamp tx ty tz qx qy qz qw\n"
                                          << "100.49 1 2 3 0 0 0 1\n"
                                          << "101.80 4 5 6 0 0 0 1\n";
  EXPECT_EQ(DetectRecordingFormat(dir), RecordingFormat::kTum);
  const Capture cap = OpenRecording(dir);
  ASSERT_EQ(cap.frames.size(), 3u);
  EXPECT_DOUBLE_EQ(cap.info.depth_scale_m, 1.0 / 5000.0);
  EXPECT_EQ(cap.info.depth.width_px, 20);
  EXPECT_DOUBLE_EQ(cap.info.depth.fx_px, 525.0);
  EXPECT_FLOAT_EQ(ReadDepthFrame(cap, 1).at(3, 3), 7501.0f / 5000.0f);
  ASSERT_TRUE(cap.frames[0].world_from_camera);  // 10 ms from a ground-truth pose
  EXPECT_TRUE(cap.frames[0].world_from_camera->position_m.isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_FALSE(cap.frames[1].world_from_camera);  // none within 20 ms
  EXPECT_NEAR(*cap.frames[2].timestamp_s, 102.5, 1e-9);
  std::filesystem::remove(dir + "/calibration.txt");
  try {
    OpenRecording(dir);
    ADD_FAILURE();
  } catch (const CaptureError& e) {
    EXPECT_NE(e.problem().find("calibration.txt"), std::string::npos);
  }
  // A depth.txt that names a file outside the folder is refused, naming the line.
  std::ofstream(dir + "/calibration.txt") << "525.0 525.0 319.5 239.5\n";
  for (const std::string& escape : {std::string("../outside.png"),
                                    std::string("/etc/passwd"),
                                    std::string("depth/../../x.png")}) {
    std::ofstream(dir + "/depth.txt") << "100.5 depth/100.5.png\n101.5 " << escape << "\n";
    try {
      OpenRecording(dir);
      ADD_FAILURE() << escape;
    } catch (const CaptureError& e) {
      EXPECT_NE(e.problem().find("line 2"), std::string::npos) << e.what();
      EXPECT_NE(e.problem().find("outside the recording's folder"), std::string::npos);
    }
  }
  std::ofstream(dir + "/depth.txt") << "100.5 depth/./100.5.png\n";  // inside: fine
  EXPECT_EQ(OpenRecording(dir).frames.size(), 1u);
}

/// A TUM folder as TUM publishes one: 640x480 depth at 5000 per metre, no intrinsics file.
void WritePublishedTum(const std::string& dir) {
  std::filesystem::create_directories(dir + "/depth");
  std::ofstream depth(dir + "/depth.txt");
  depth << "# depth maps\n# file: 'rgbd_dataset'\n# timestamp filename\n";
  for (int i = 0; i < 2; ++i) {
    const std::string name = "depth/" + std::to_string(200 + i) + ".000000.png";
    WritePng16(dir + "/" + name, 640, 480, 10000);  // 2 m
    depth << (200 + i) << ".000000 " << name << "\n";
  }
}

TEST(Recording, TumFoldersTakeTheCameraTheirNameGivesAndTheirAccelerometer) {
  testing::TempDir tmp;
  // Named by a camera: TUM's calibration of it.
  const std::string fr3 = tmp / "rgbd_dataset_freiburg3_long_office_household";
  WritePublishedTum(fr3);
  Capture cap = OpenRecording(fr3);
  EXPECT_DOUBLE_EQ(cap.info.depth.fx_px, 535.4);
  EXPECT_DOUBLE_EQ(cap.info.depth.fy_px, 539.2);
  EXPECT_DOUBLE_EQ(cap.info.depth.cx_px, 320.1);
  EXPECT_DOUBLE_EQ(cap.info.depth.cy_px, 247.6);
  EXPECT_TRUE(cap.warnings.empty());
  EXPECT_FALSE(cap.Gravity(0));  // no accelerometer.txt
  // freiburg1 and 2, also with a trailing slash.
  const std::string fr1 = tmp / "rgbd_dataset_freiburg1_desk";
  WritePublishedTum(fr1);
  EXPECT_DOUBLE_EQ(OpenRecording(fr1 + "/").info.depth.fx_px, 517.3);
  const std::string fr2 = tmp / "rgbd_dataset_freiburg2_xyz";
  WritePublishedTum(fr2);
  EXPECT_DOUBLE_EQ(OpenRecording(fr2).info.depth.cy_px, 249.7);
  // No camera in the name: TUM's default, with a warning saying so.
  const std::string plain = tmp / "my_sequence";
  WritePublishedTum(plain);
  cap = OpenRecording(plain);
  EXPECT_DOUBLE_EQ(cap.info.depth.fx_px, 525.0);
  EXPECT_DOUBLE_EQ(cap.info.depth.cx_px, 319.5);
  EXPECT_DOUBLE_EQ(cap.info.depth.cy_px, 239.5);
  ASSERT_EQ(cap.warnings.size(), 1u);
  EXPECT_NE(cap.warnings[0].find("--intrinsics"), std::string::npos);
  // --intrinsics: in place of the lookup, and of any recording's own.
  RecordingOptions given;
  ParseIntrinsics("600,601.5, 330 250", &given);
  cap = OpenRecording(plain, given);
  EXPECT_DOUBLE_EQ(cap.info.depth.fx_px, 600.0);
  EXPECT_DOUBLE_EQ(cap.info.depth.fy_px, 601.5);
  EXPECT_TRUE(cap.warnings.empty());
  const Capture example =
      OpenRecording(std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single", given);
  EXPECT_DOUBLE_EQ(example.info.depth.cx_px, 330.0);
  EXPECT_EQ(example.info.depth.width_px, 848);
  for (const char* bad : {"600,601,330", "600,x,330,250", "-1,600,330,250", "1,2,3,4,5"})
    EXPECT_THROW(ParseIntrinsics(bad, &given), std::invalid_argument) << bad;
  // accelerometer.txt: the reaction to gravity in the Kinect's axes (x left, y up, z
  // forward), averaged within 0.1 s of each frame. A camera pitched 45 degrees down at a
  // desk reads +y (up is above the image) and -z (up is behind the view), and its gravity
  // points down the image and forward.
  std::ofstream(plain + "/accelerometer.txt") << "# accelerometer data\n# timestamp ax ay az\n"
                                              << "199.95 0.0 6.90 -6.96\n"
                                              << "200.05 0.0 6.96 -6.90\n";
  cap = OpenRecording(plain, given);
  ASSERT_TRUE(cap.Gravity(0));
  EXPECT_TRUE(cap.Gravity(0)->isApprox(Eigen::Vector3d(0.0, 1.0, 1.0).normalized(), 1e-9));
  EXPECT_FALSE(cap.Gravity(1));  // none within 0.1 s of 201.0
  // Depth of another size without an intrinsics file: an error that says what to give.
  const std::string small = tmp / "rgbd_dataset_freiburg1_small";
  std::filesystem::create_directories(small + "/depth");
  WritePng16(small + "/depth/1.png", 320, 240, 10000);
  std::ofstream(small + "/depth.txt") << "1.0 depth/1.png\n";
  try {
    OpenRecording(small);
    ADD_FAILURE();
  } catch (const CaptureError& e) {
    EXPECT_NE(e.problem().find("320x240"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("--intrinsics fx,fy,cx,cy"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forsense3d

#include <sqlite3.h>

namespace forsense3d {
namespace {

/// A rosbag2 sqlite3 storage file with realsense-ros 4.x (ROS 2) topics.
void WriteDb3(const std::string& path, int first, int frames) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  auto exec = [&](const std::string& sql) {
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  };
  exec(
      "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
      "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)");
  exec(
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp "
      "INTEGER NOT NULL, data BLOB NOT NULL)");
  exec(
      "INSERT INTO topics VALUES(1, '/camera/camera/depth/image_rect_raw', "
      "'sensor_msgs/msg/Image', 'cdr', '')");
  exec(
      "INSERT INTO topics VALUES(2, '/camera/camera/depth/camera_info', "
      "'sensor_msgs/msg/CameraInfo', 'cdr', '')");
  exec(
      "INSERT INTO topics VALUES(3, '/camera/camera/accel/sample', 'sensor_msgs/msg/Imu', "
      "'cdr', '')");
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(
      sqlite3_prepare_v2(
          db, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?,?,?)", -1, &st, nullptr),
      SQLITE_OK);
  auto insert = [&](int topic, uint64_t t, const std::vector<uint8_t>& data) {
    sqlite3_bind_int(st, 1, topic);
    sqlite3_bind_int64(st, 2, static_cast<sqlite3_int64>(t));
    sqlite3_bind_blob(st, 3, data.data(), static_cast<int>(data.size()), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(st), SQLITE_DONE);
    sqlite3_reset(st);
  };
  for (int i = first; i < first + frames; ++i) {
    insert(2, FrameTime(i), EncodeCameraInfo(Info(), RosSerialization::kCdr));
    RosImu imu;
    imu.linear_acceleration = Eigen::Vector3d(0.0, -9.8, 0.0);
    insert(3, FrameTime(i) + 1000, EncodeImu(imu, RosSerialization::kCdr));
    insert(1,
           FrameTime(i),
           EncodeImage(Depth16(static_cast<uint16_t>(3000 + i)), RosSerialization::kCdr));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST(Recording, Rosbag2SqliteFolders) {
  testing::TempDir tmp;
  const std::string dir = tmp / "rec";
  std::filesystem::create_directories(dir);
  WriteDb3(dir + "/rec_0.db3", 0, 3);
  WriteDb3(dir + "/rec_1.db3", 3, 2);
  std::ofstream(dir + "/metadata.yaml") << "rosbag2_bagfile_information:\n  version: 5\n"
                                           "  storage_identifier: sqlite3\n"
                                           "  relative_file_paths:\n    - rec_0.db3\n"
                                           "    - rec_1.db3\n  duration:\n    nanoseconds: 1\n";
  EXPECT_EQ(DetectRecordingFormat(dir), RecordingFormat::kRosbag2);
  Capture cap = OpenRecording(dir);
  EXPECT_EQ(FormatDescription(cap), "rosbag2 (sqlite3)");
  ASSERT_EQ(cap.frames.size(), 5u) << (cap.warnings.empty() ? "" : cap.warnings[0]);
  EXPECT_TRUE(cap.warnings.empty());
  EXPECT_DOUBLE_EQ(cap.info.depth.fy_px, 51.0);
  EXPECT_FLOAT_EQ(ReadDepthFrame(cap, 4).at(0, 0), 3.004f);
  EXPECT_TRUE(cap.Gravity(0)->isApprox(Eigen::Vector3d(0, 1, 0)));
  // The second file missing: said, and the first's frames read.
  std::filesystem::remove(dir + "/rec_1.db3");
  cap = OpenRecording(dir);
  EXPECT_EQ(cap.frames.size(), 3u);
  ASSERT_FALSE(cap.warnings.empty());
  EXPECT_NE(cap.warnings[0].find("rec_1.db3, which is missing"), std::string::npos)
      << cap.warnings[0];
  // No metadata.yaml (a cut-short recording): the .db3's own topics table.
  std::filesystem::remove(dir + "/metadata.yaml");
  cap = OpenRecording(dir);
  EXPECT_EQ(cap.frames.size(), 3u);
  EXPECT_NE(cap.warnings[0].find("no metadata.yaml"), std::string::npos);
  // The .db3 alone.
  EXPECT_EQ(DetectRecordingFormat(dir + "/rec_0.db3"), RecordingFormat::kRosbag2);
  EXPECT_EQ(OpenRecording(dir + "/rec_0.db3").frames.size(), 3u);
  // Nothing left: an error naming the folder.
  std::filesystem::remove(dir + "/rec_0.db3");
  std::ofstream(dir + "/metadata.yaml") << "rosbag2_bagfile_information:\n"
                                           "  relative_file_paths:\n    - rec_0.db3\n";
  try {
    OpenRecording(dir);
    ADD_FAILURE();
  } catch (const CaptureError& e) {
    EXPECT_NE(e.file().find("metadata.yaml"), std::string::npos);
  }
}

TEST(Recording, ADb3IsReadAsUntrusted) {
  testing::TempDir tmp;
  const std::string dir = tmp / "rec";
  std::filesystem::create_directories(dir);
  WriteDb3(dir + "/rec_0.db3", 0, 3);
  // metadata.yaml naming files outside the folder: left out, said.
  WriteDb3(tmp / "outside.db3", 3, 2);
  std::ofstream(dir + "/metadata.yaml") << "rosbag2_bagfile_information:\n"
                                           "  relative_file_paths:\n    - rec_0.db3\n"
                                           "    - ../outside.db3\n    - " +
                                               (tmp / "outside.db3") + "\n";
  Capture cap = OpenRecording(dir);
  EXPECT_EQ(cap.frames.size(), 3u);
  int outside = 0;
  for (const std::string& w : cap.warnings)
    outside += w.find("outside the recording's folder") != std::string::npos;
  EXPECT_EQ(outside, 2);
  // "messages" a view that never ends (a recursive CTE): refused at once, not scanned.
  const std::string bad = tmp / "view.db3";
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(bad.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db,
                           "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, "
                           "serialization_format TEXT, offered_qos_profiles TEXT);"
                           "INSERT INTO topics VALUES(1, '/camera/depth/image_rect_raw', "
                           "'sensor_msgs/msg/Image', 'cdr', '');"
                           "CREATE VIEW messages AS WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL "
                           "SELECT x + 1 FROM c) SELECT x AS id, 1 AS topic_id, x AS timestamp, "
                           "x'00' AS data FROM c;",
                           nullptr,
                           nullptr,
                           nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  try {
    const Capture c = OpenRecording(bad);
    bool said = false;
    for (const std::string& w : c.warnings) said |= w.find("not a table") != std::string::npos;
    EXPECT_TRUE(said);
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("not a table"), std::string::npos) << e.what();
  }
}

TEST(Recording, ADamagedDb3IsReportedNotFatal) {
  testing::TempDir tmp;
  WriteDb3(tmp / "a.db3", 0, 40);
  // Overwrite the middle of the file: SQLite reports the damage when it reaches it.
  std::fstream f(tmp / "a.db3", std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(0, std::ios::end);
  const std::streamoff size = f.tellp();
  f.seekp(size / 2);
  const std::string junk(8192, '\x5a');
  f.write(junk.data(), static_cast<std::streamsize>(std::min<std::streamoff>(8192, size / 2 - 1)));
  f.close();
  const Capture cap = OpenRecording(tmp / "a.db3");
  ASSERT_FALSE(cap.frames.empty());
  int read = 0, failed = 0;
  for (size_t i = 0; i < cap.frames.size(); ++i) {
    try {
      ReadDepthFrame(cap, i);
      ++read;
    } catch (const CaptureError& e) {
      ++failed;
      EXPECT_NE(e.problem().find("messages row id"), std::string::npos) << e.problem();
    }
  }
  // SQLite stops at the damaged page: the rows before it are listed, and each reads.
  ASSERT_EQ(cap.warnings.size(), 1u);
  EXPECT_NE(cap.warnings[0].find("damaged after row id"), std::string::npos) << cap.warnings[0];
  EXPECT_LT(cap.frames.size(), 40u);
  EXPECT_EQ(failed, 0);
  EXPECT_EQ(read, static_cast<int>(cap.frames.size()));
  EXPECT_GT(read, 0);
}

}  // namespace
}  // namespace forsense3d
