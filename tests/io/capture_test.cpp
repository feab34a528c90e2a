#include "forsense3d/io/capture.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../test_util.hpp"
#include "capture_fixtures.hpp"
#include "forsense3d/io/capture_writer.hpp"

namespace forsense3d {
namespace {

namespace fs = std::filesystem;
using namespace testing::capture;
using testing::TempDir;

TEST(ReadDepthFrame, EightBitPng) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  cv::imwrite(tmp / "depth/000000.png", cv::Mat(48, 64, CV_8UC1, cv::Scalar(10)));
  ExpectCaptureError(tmp.str(), "000000.png", "16-bit");
}

TEST(ReadDepthFrame, RgbPng) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  cv::imwrite(tmp / "depth/000000.png", cv::Mat(48, 64, CV_16UC3, cv::Scalar(10, 10, 10)));
  ExpectCaptureError(tmp.str(), "000000.png", "single-channel");
}

TEST(ReadDepthFrame, SizeDiffersFromCaptureJson) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  cv::imwrite(tmp / "depth/000000.png", cv::Mat(40, 64, CV_16UC1, cv::Scalar(10)));
  ExpectCaptureError(tmp.str(), "000000.png", "64x40 but capture.json says 64x48");
}

TEST(ReadDepthFrame, UnreadablePng) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  WriteText(tmp / "depth/000000.png", "this is not a png");
  ExpectCaptureError(tmp.str(), "000000.png", "unreadable PNG");
}

TEST(ReadDepthFrame, CorruptImageDataAfterAValidHeader) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  std::ifstream in(tmp / "depth/000000.png", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  ASSERT_GT(bytes.size(), 60u);
  for (size_t i = 41; i < bytes.size(); ++i) bytes[i] = static_cast<char>(0xA5 ^ i);
  std::ofstream(tmp / "depth/000000.png", std::ios::binary) << bytes;
  ExpectCaptureError(tmp.str(), "000000.png", "unreadable PNG");
}

TEST(CheckDepthFrameHeader, FindsHeaderProblemsWithoutDecoding) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  const Capture cap = OpenCapture(tmp.str());
  EXPECT_NO_THROW(CheckDepthFrameHeader(cap, 0));
  cv::imwrite(tmp / "depth/000000.png", cv::Mat(48, 64, CV_8UC1, cv::Scalar(10)));
  EXPECT_THROW(CheckDepthFrameHeader(cap, 0), CaptureError);
}

}  // namespace
}  // namespace forsense3d

namespace forsense3d {
namespace {

TEST(ReadRgbFrame, WrongSizeOrMissingImageIsACaptureError) {
  testing::TempDir tmp;
  MakeValidCapture(tmp.str());
  WriteText(
      tmp / "capture.json",
      R"({"format": "forsense3d-capture/1", "depth": {)" + std::string(kGoodDepth) +
          R"(}, "rgb": {"width": 128, "height": 96, "fx": 100, "fy": 100, "cx": 64, "cy": 48}})");
  EXPECT_THROW(ReadRgbFrame(OpenCapture(tmp.str()), 0), CaptureError);  // none
  fs::create_directories(tmp / "rgb");
  cv::imwrite(tmp / "rgb/000000.jpg", cv::Mat(40, 50, CV_8UC3, cv::Scalar(1, 2, 3)));
  try {
    ReadRgbFrame(OpenCapture(tmp.str()), 0);
    FAIL();
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("50x40 but capture.json says 128x96"), std::string::npos)
        << e.what();
  }
  // A small PNG whose header claims 30000x30000 pixels is refused before it is decoded; an
  // image in another format is refused.
  fs::remove(tmp / "rgb/000000.jpg");
  cv::imwrite(tmp / "rgb/000000.png", cv::Mat(40, 50, CV_8UC3, cv::Scalar(1, 2, 3)));
  std::string png = testing::Slurp(tmp / "rgb/000000.png");
  const char huge[8] = {0, 0, 0x75, 0x30, 0, 0, 0x75, 0x30};  // 30000, big-endian
  png.replace(16, 8, huge, 8);
  WriteText(tmp / "rgb/000000.png", png);
  try {
    ReadRgbFrame(OpenCapture(tmp.str()), 0);
    FAIL();
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("30000x30000 pixels (at most 16384"), std::string::npos)
        << e.what();
  }
  WriteText(tmp / "rgb/000000.png", "BM not a png");
  try {
    ReadRgbFrame(OpenCapture(tmp.str()), 0);
    FAIL();
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("not a PNG or JPEG"), std::string::npos) << e.what();
  }
}

TEST(ReadDepthFrame, TheSaturatedCodeAndDepthBeyondTheRangeAreNoData) {
  TempDir tmp;
  fs::create_directories(tmp / "depth");
  cv::Mat m(48, 64, CV_16UC1, cv::Scalar(1500));
  for (int u = 0; u < 10; ++u) m.at<uint16_t>(5, u) = 65535;  // the saturated code
  for (int u = 0; u < 4; ++u) m.at<uint16_t>(6, u) = 30000;   // 30 m: beyond 20 m
  for (int u = 0; u < 3; ++u) m.at<uint16_t>(7, u) = 4500;    // 4.5 m
  cv::imwrite(tmp / "depth/000000.png", m);
  WriteText(tmp / "capture.json", CaptureJson(kGoodDepth));
  {
    const Capture cap = OpenCapture(tmp.str());
    EXPECT_EQ(cap.info.max_range_m, 0.0);
    DepthDrops drops;
    const DepthImage d = ReadDepthFrame(cap, 0, &drops);
    EXPECT_EQ(drops.saturated, 10);
    EXPECT_EQ(drops.beyond_range, 4);
    EXPECT_EQ(drops.total(), 14);
    EXPECT_EQ(d.NumValid(), 48 * 64 - 14);
    EXPECT_FALSE(d.valid(0, 5));
    EXPECT_FALSE(d.valid(0, 6));
    EXPECT_FLOAT_EQ(d.at(0, 7), 4.5f);
    EXPECT_FLOAT_EQ(d.at(20, 20), 1.5f);
  }
  // The range capture.json states: 4.5 m is beyond 4 m.
  WriteText(tmp / "capture.json", CaptureJson(std::string(kGoodDepth) + R"(, "max_range_m": 4.0)"));
  const Capture cap = OpenCapture(tmp.str());
  EXPECT_EQ(cap.info.max_range_m, 4.0);
  DepthDrops drops;
  const DepthImage d = ReadDepthFrame(cap, 0, &drops);
  EXPECT_EQ(drops.saturated, 10);
  EXPECT_EQ(drops.beyond_range, 7);
  EXPECT_FALSE(d.valid(0, 7));
  WriteText(tmp / "capture.json", CaptureJson(std::string(kGoodDepth) + R"(, "max_range_m": -1)"));
  ExpectCaptureError(tmp.str(), "capture.json", "max_range_m");
}

/// A recording's frames as its reader gives them: in metres already.
class MetresSource : public FrameSource {
 public:
  explicit MetresSource(DepthImage d) : d_(std::move(d)) {}
  DepthImage ReadDepth(size_t) const override { return d_; }

 private:
  DepthImage d_;
};

TEST(ReadDepthFrame, ARecordingsSaturatedCodeInMetresIsNoDataToo) {
  DepthImage d(64, 48);
  for (float& z : d.depth_m) z = 2.0f;
  d.at(0, 0) = 65535 * 0.001f;  // a 16-bit bag's saturated code, converted by its reader
  d.at(1, 0) = std::numeric_limits<float>::quiet_NaN();  // a float image's no data
  d.at(2, 0) = 25.0f;                                    // beyond the default 20 m
  d.at(3, 0) = std::numeric_limits<float>::infinity();
  d.at(4, 0) = -0.5f;  // no depth, and none of the counted kinds
  d.at(5, 0) = 0.0f;
  Capture cap;
  cap.info.depth.width_px = 64;
  cap.info.depth.height_px = 48;
  cap.info.depth_scale_m = 0.001;
  cap.frames.resize(1);
  cap.source = std::make_shared<MetresSource>(d);
  DepthDrops drops;
  const DepthImage back = ReadDepthFrame(cap, 0, &drops);
  EXPECT_EQ(drops.saturated, 1);
  EXPECT_EQ(drops.not_finite, 2);
  EXPECT_EQ(drops.beyond_range, 1);
  EXPECT_EQ(back.NumValid(), 64 * 48 - 6);
  for (int u = 0; u < 6; ++u) EXPECT_EQ(back.at(u, 0), 0.0f) << u;
  EXPECT_EQ(back.at(6, 0), 2.0f);
  cap.info.max_range_m = 1.5;  // a bag's "Max Distance": every pixel beyond it
  EXPECT_EQ(ReadDepthFrame(cap, 0).NumValid(), 0);
}

TEST(Capture, EachFormatIsDescribedInWords) {
  Capture c;
  EXPECT_EQ(FormatDescription(c), "capture");
  c.format = RecordingFormat::kRos1Bag;
  EXPECT_EQ(FormatDescription(c), "ROS 1 bag");
  c.format = RecordingFormat::kRosbag2;
  c.storage = Rosbag2Storage::kSqlite3;
  EXPECT_EQ(FormatDescription(c), "rosbag2 (sqlite3)");
  c.storage = Rosbag2Storage::kMcap;
  EXPECT_EQ(FormatDescription(c), "rosbag2 (MCAP)");
  c.format = RecordingFormat::kMcap;
  EXPECT_EQ(FormatDescription(c), "MCAP");
  c.format = RecordingFormat::kStrayScanner;
  EXPECT_EQ(FormatDescription(c), "Stray Scanner folder");
  c.format = RecordingFormat::kTum;
  EXPECT_EQ(FormatDescription(c), "TUM RGB-D folder");
}

}  // namespace
}  // namespace forsense3d
