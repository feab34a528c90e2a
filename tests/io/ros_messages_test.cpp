#include "forsense3d/io/ros_messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "forsense3d/io/ros_message_encoders.hpp"
#include "ros_fixtures.hpp"

namespace forsense3d {
namespace {

using test::DepthImage16;

TEST(RosMessages, ImagesRoundTripInBothSerialisations) {
  const RosImage im = DepthImage16(5, 3);
  for (RosSerialization s : {RosSerialization::kRos1, RosSerialization::kCdr}) {
    const std::vector<uint8_t> bytes = s == RosSerialization::kRos1
                                           ? EncodeImage(im, RosSerialization::kRos1)
                                           : EncodeImage(im, RosSerialization::kCdr);
    const RosImage back = DecodeImage(bytes.data(), bytes.size(), s);
    EXPECT_EQ(back.header.stamp_ns, im.header.stamp_ns);
    EXPECT_EQ(back.header.frame_id, im.header.frame_id);
    EXPECT_EQ(back.width, 5u);
    EXPECT_EQ(back.height, 3u);
    EXPECT_EQ(back.encoding, "16UC1");
    EXPECT_EQ(back.step, 10u);
    EXPECT_EQ(back.data, im.data);
    const DepthImage d = DepthFromImage(back, 0.001);
    EXPECT_FLOAT_EQ(d.at(0, 0), 1.0f);
    EXPECT_FLOAT_EQ(d.at(4, 2), 1.014f);
    EXPECT_EQ(d.at(0, 1), 0.0f);  // pixel 5: no depth
  }
}

TEST(RosMessages, CameraInfoAndImuRoundTrip) {
  RosCameraInfo c;
  c.header.stamp_ns = 7;
  c.width = 848;
  c.height = 480;
  c.distortion_model = "plumb_bob";
  c.d = {0.1, -0.2, 0.0, 0.0, 0.01};
  c.k = {421.5, 0, 424.25, 0, 421.0, 239.5, 0, 0, 1};
  RosImu imu;
  imu.header.stamp_ns = 99;
  imu.linear_acceleration = Eigen::Vector3d(0.1, -9.8, 0.3);
  for (RosSerialization s : {RosSerialization::kRos1, RosSerialization::kCdr}) {
    const auto cb = s == RosSerialization::kRos1 ? EncodeCameraInfo(c, RosSerialization::kRos1)
                                                 : EncodeCameraInfo(c, RosSerialization::kCdr);
    const RosCameraInfo cc = DecodeCameraInfo(cb.data(), cb.size(), s);
    EXPECT_EQ(cc.width, 848u);
    EXPECT_EQ(cc.distortion_model, "plumb_bob");
    EXPECT_EQ(cc.d, c.d);
    const Intrinsics k = cc.ToIntrinsics();
    EXPECT_EQ(k.width_px, 848);
    EXPECT_DOUBLE_EQ(k.fx_px, 421.5);
    EXPECT_DOUBLE_EQ(k.fy_px, 421.0);
    EXPECT_DOUBLE_EQ(k.cx_px, 424.25);
    EXPECT_DOUBLE_EQ(k.cy_px, 239.5);
    const auto ib = s == RosSerialization::kRos1 ? EncodeImu(imu, RosSerialization::kRos1)
                                                 : EncodeImu(imu, RosSerialization::kCdr);
    const RosImu ii = DecodeImu(ib.data(), ib.size(), s);
    EXPECT_EQ(ii.header.stamp_ns, 99u);
    EXPECT_EQ(ii.linear_acceleration, imu.linear_acceleration);
  }
  RosCameraInfo zero = c;
  zero.k = {};
  EXPECT_THROW(zero.ToIntrinsics(), MessageError);
}

TEST(RosMessages, KeyValuesAndTransformsRoundTripAndRefuseTheirPrefixes) {
  const RosKeyValue kv{"Serial Number", "728612070259"};
  RosTransform t;
  t.translation_m = Eigen::Vector3d(0.0147, 0.0001, 0.0003);
  t.rotation_xyzw = Eigen::Vector4d(0.001, -0.002, 0.003, 0.99999);
  for (RosSerialization s : {RosSerialization::kRos1, RosSerialization::kCdr}) {
    const std::vector<uint8_t> kb = EncodeKeyValue(kv, s);
    const RosKeyValue back = DecodeKeyValue(kb.data(), kb.size(), s);
    EXPECT_EQ(back.key, kv.key);
    EXPECT_EQ(back.value, kv.value);
    const std::vector<uint8_t> tb = EncodeTransform(t, s);
    const RosTransform tt = DecodeTransform(tb.data(), tb.size(), s);
    EXPECT_EQ(tt.translation_m, t.translation_m);
    EXPECT_EQ(tt.rotation_xyzw, t.rotation_xyzw);
    for (size_t n = 0; n < kb.size(); ++n)
      EXPECT_THROW(DecodeKeyValue(kb.data(), n, s), MessageError) << n;
    for (size_t n = 0; n < tb.size(); ++n)
      EXPECT_THROW(DecodeTransform(tb.data(), n, s), MessageError) << n;
  }
  // ROS 1: two u32-counted strings, nothing else.
  EXPECT_EQ(EncodeKeyValue(kv, RosSerialization::kRos1).size(), 4u + 13u + 4u + 12u);
}

TEST(RosMessages, TruncatedOrLyingMessagesAreErrorsNotAllocations) {
  const RosImage im = DepthImage16(8, 8);
  for (RosSerialization s : {RosSerialization::kRos1, RosSerialization::kCdr}) {
    const std::vector<uint8_t> b = s == RosSerialization::kRos1
                                       ? EncodeImage(im, RosSerialization::kRos1)
                                       : EncodeImage(im, RosSerialization::kCdr);
    // Every prefix of the message fails cleanly.
    for (size_t n = 0; n < b.size(); ++n)
      EXPECT_THROW(DecodeImage(b.data(), n, s), MessageError) << n;
    // A data length of 4 GB in a 200-byte message: an error, before any allocation.
    std::vector<uint8_t> lie = b;
    const size_t count_at = lie.size() - im.data.size() - 4;
    const uint32_t huge = 0xfffffff0u;
    std::memcpy(lie.data() + count_at, &huge, 4);
    try {
      DecodeImage(lie.data(), lie.size(), s);
      ADD_FAILURE() << "no error";
    } catch (const MessageError& e) {
      EXPECT_NE(std::string(e.what()).find("sensor_msgs/Image"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bytes left"), std::string::npos) << e.what();
    }
  }
}

// Rows padded beyond their pixels, in either byte order: each pixel read from its own row.
TEST(RosMessages, SixteenBitDepthWithPaddedRowsInEitherByteOrder) {
  for (const bool big : {false, true}) {
    RosImage im;
    im.width = 3;
    im.height = 2;
    im.encoding = "16UC1";
    im.big_endian = big;
    im.step = 8;  // 6 bytes of pixels and 2 of padding
    im.data.assign(16, 0xff);
    for (uint32_t v = 0; v < 2; ++v)
      for (uint32_t u = 0; u < 3; ++u) {
        const uint16_t q = static_cast<uint16_t>(1000 + 10 * v + u);
        uint8_t* at = im.data.data() + v * im.step + 2 * u;
        at[big ? 1 : 0] = static_cast<uint8_t>(q & 0xff);
        at[big ? 0 : 1] = static_cast<uint8_t>(q >> 8);
      }
    const DepthImage d = DepthFromImage(im, 0.001);
    for (int v = 0; v < 2; ++v)
      for (int u = 0; u < 3; ++u)
        EXPECT_EQ(d.at(u, v), static_cast<float>(1000 + 10 * v + u) * 0.001f)
            << u << "," << v << (big ? " big-endian" : "");
  }
}

TEST(RosMessages, DepthEncodingsAndBadImages) {
  RosImage im = DepthImage16(4, 2);
  im.encoding = "mono16";
  EXPECT_FLOAT_EQ(DepthFromImage(im, 0.0001).at(1, 0), 0.1001f);  // 1001 x 0.1 mm
  // 32FC1 metres: NaN, inf and negatives are no depth.
  RosImage f;
  f.width = 4;
  f.height = 1;
  f.encoding = "32FC1";
  f.step = 16;
  const float vals[4] = {1.25f,
                         std::numeric_limits<float>::quiet_NaN(),
                         std::numeric_limits<float>::infinity(),
                         -1.0f};
  f.data.resize(16);
  std::memcpy(f.data.data(), vals, 16);
  const DepthImage d = DepthFromImage(f, 1.0);
  EXPECT_FLOAT_EQ(d.at(0, 0), 1.25f);
  EXPECT_EQ(d.at(1, 0), 0.0f);
  EXPECT_EQ(d.at(2, 0), 0.0f);
  EXPECT_EQ(d.at(3, 0), 0.0f);
  RosImage rgb = im;
  rgb.encoding = "rgb8";
  EXPECT_THROW(DepthFromImage(rgb, 0.001), MessageError);
  RosImage short_data = im;
  short_data.data.resize(10);
  EXPECT_THROW(DepthFromImage(short_data, 0.001), MessageError);
  RosImage bad_step = im;
  bad_step.step = 4;
  EXPECT_THROW(DepthFromImage(bad_step, 0.001), MessageError);
  // Colour: bgr8 comes out as RGB.
  RosImage c;
  c.width = 1;
  c.height = 1;
  c.encoding = "bgr8";
  c.step = 3;
  c.data = {10, 20, 30};
  const RgbImage out = RgbFromImage(c);
  EXPECT_EQ(out.at(0, 0)[0], 30);
  EXPECT_EQ(out.at(0, 0)[2], 10);
}

}  // namespace
}  // namespace forsense3d

namespace forsense3d {
namespace {

TEST(RosMessages, PosesFromPoseStampedAndOdometry) {
  RosPose p;
  p.header.stamp_ns = 1500000000ull;
  p.header.frame_id = "world";
  p.position_m = Eigen::Vector3d(1.0, -2.0, 1.4);
  p.orientation_xyzw = Eigen::Vector4d(0.0, 0.0, std::sin(0.3), std::cos(0.3));
  const std::vector<uint8_t> b = EncodePoseStamped(p, RosSerialization::kRos1);
  const RosPose q = DecodePoseStamped(b.data(), b.size(), RosSerialization::kRos1);
  EXPECT_EQ(q.header.stamp_ns, p.header.stamp_ns);
  EXPECT_EQ(q.header.frame_id, "world");
  EXPECT_EQ(q.position_m, p.position_m);
  EXPECT_EQ(q.orientation_xyzw, p.orientation_xyzw);
  EXPECT_THROW(DecodePoseStamped(b.data(), b.size() - 8, RosSerialization::kRos1), MessageError);
  // nav_msgs/Odometry: the PoseStamped's header, a child frame, then the same pose (and
  // covariances and a twist that are not read).
  std::vector<uint8_t> odom(b.begin(), b.begin() + 4 + 8 + 4 + 5);  // seq, stamp, "world"
  const std::string child = "camera_depth_optical_frame";
  const uint32_t n = static_cast<uint32_t>(child.size());
  for (int k = 0; k < 4; ++k) odom.push_back(static_cast<uint8_t>(n >> (8 * k)));
  odom.insert(odom.end(), child.begin(), child.end());
  odom.insert(odom.end(), b.begin() + 21, b.end());        // the pose
  odom.insert(odom.end(), (36 + 6 + 36) * 8, uint8_t{0});  // covariance, twist
  const RosPose o = DecodeOdometry(odom.data(), odom.size(), RosSerialization::kRos1);
  EXPECT_EQ(o.child_frame_id, child);
  EXPECT_EQ(o.position_m, p.position_m);
  EXPECT_EQ(o.orientation_xyzw, p.orientation_xyzw);
}

}  // namespace
}  // namespace forsense3d
