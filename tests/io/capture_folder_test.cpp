#include "forsense3d/io/capture_folder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../test_util.hpp"
#include "capture_fixtures.hpp"

namespace forsense3d {
namespace {

using namespace testing::capture;
using testing::TempDir;

TEST(OpenCapture, TakesFramesInLexicalOrderAndFindsRgbAndTruth) {
  TempDir tmp;
  const std::string dir = tmp.str();
  MakeValidCapture(dir);
  cv::Mat m(48, 64, CV_16UC1, cv::Scalar(1000));
  cv::imwrite(dir + "/depth/a10.png", m);
  cv::imwrite(dir + "/depth/a09.png", m);
  fs::create_directories(dir + "/rgb");
  cv::imwrite(dir + "/rgb/a10.jpg", cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  WriteText(dir + "/truth.json", R"({"trees": []})");
  WriteText(dir + "/depth/notes.txt", "ignored");
  const Capture cap = OpenCapture(dir);
  ASSERT_EQ(cap.frames.size(), 3u);
  EXPECT_EQ(cap.frames[0].name, "000000");
  EXPECT_EQ(cap.frames[1].name, "a09");
  EXPECT_EQ(cap.frames[2].name, "a10");
  EXPECT_TRUE(cap.frames[1].rgb_path.empty());
  EXPECT_FALSE(cap.frames[2].rgb_path.empty());
  EXPECT_FALSE(cap.truth_path.empty());
}

TEST(OpenCapture, IgnoresUnknownKeysAndAcceptsNoGravity) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  WriteText(tmp / "capture.json",
            R"({"format": "forsense3d-capture/1", "sensor": "phone", "vendor_extra": {"a": 1},
                "depth": {)" +
                std::string(kGoodDepth) + R"(, "model": "x"}})");
  const Capture cap = OpenCapture(tmp.str());
  EXPECT_FALSE(cap.info.gravity_in_camera.has_value());
  EXPECT_FALSE(cap.Gravity(0).has_value());
}

TEST(OpenCapture, MissingCaptureJson) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  fs::remove(tmp / "capture.json");
  ExpectCaptureError(tmp.str(), "capture.json", "missing");
}

TEST(OpenCapture, MalformedJson) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  WriteText(tmp / "capture.json", "{\"format\": ");
  ExpectCaptureError(tmp.str(), "capture.json", "not valid JSON");
}

TEST(OpenCapture, WrongFormatString) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  WriteText(tmp / "capture.json",
            R"({"format": "other/2", "depth": {)" + std::string(kGoodDepth) + "}}");
  ExpectCaptureError(tmp.str(), "capture.json", "unsupported format");
}

TEST(OpenCapture, NonPositiveOrNonFiniteIntrinsics) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"("width": 64, "height": 48, "fx": 0.0, "fy": 50.0, "cx": 32.0, "cy": 24.0, "depth_scale": 0.001)",
       "fx"},
      {R"("width": 64, "height": 48, "fx": 50.0, "fy": -5.0, "cx": 32.0, "cy": 24.0, "depth_scale": 0.001)",
       "fy"},
      {R"("width": 64, "height": 48, "fx": 1e999, "fy": 50.0, "cx": 32.0, "cy": 24.0, "depth_scale": 0.001)",
       "number overflow"},
      {R"("width": 64, "height": 48, "fx": 50.0, "fy": 50.0, "cx": 32.0, "cy": 24.0, "depth_scale": 0)",
       "depth_scale"},
      {R"("width": 0, "height": 48, "fx": 50.0, "fy": 50.0, "cx": 32.0, "cy": 24.0, "depth_scale": 0.001)",
       "width"},
      {R"("width": 64, "height": 48, "fy": 50.0, "cx": 32.0, "cy": 24.0, "depth_scale": 0.001)",
       "fx is missing"},
  };
  for (const auto& [fields, needle] : cases) {
    TempDir tmp;
    MakeValidCapture(tmp.str());
    WriteText(tmp / "capture.json", CaptureJson(fields));
    SCOPED_TRACE(fields);
    ExpectCaptureError(tmp.str(), "capture.json", needle);
  }
}

TEST(OpenCapture, NonFiniteIntrinsicsWrittenAsStringsAreRejected) {
  // JSON has no NaN literal; writers that emit one produce invalid JSON or a string.
  TempDir tmp;
  MakeValidCapture(tmp.str());
  WriteText(
      tmp / "capture.json",
      CaptureJson(
          R"("width": 64, "height": 48, "fx": "nan", "fy": 50.0, "cx": 32.0, "cy": 24.0, "depth_scale": 0.001)"));
  ExpectCaptureError(tmp.str(), "capture.json", "fx must be a number");
  WriteText(
      tmp / "capture.json",
      CaptureJson(
          R"("width": 64, "height": 48, "fx": NaN, "fy": 50.0, "cx": 32.0, "cy": 24.0, "depth_scale": 0.001)"));
  ExpectCaptureError(tmp.str(), "capture.json", "not valid JSON");
}

TEST(OpenCapture, BadGravity) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  WriteText(tmp / "capture.json",
            R"({"format": "forsense3d-capture/1", "depth": {)" + std::string(kGoodDepth) +
                R"(}, "gravity": [0, 0, 0]})");
  ExpectCaptureError(tmp.str(), "capture.json", "zero vector");
  WriteText(tmp / "capture.json",
            R"({"format": "forsense3d-capture/1", "depth": {)" + std::string(kGoodDepth) +
                R"(}, "gravity": [0, 1]})");
  ExpectCaptureError(tmp.str(), "capture.json", "three numbers");
}

TEST(OpenCapture, EmptyOrMissingDepthFolder) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  fs::remove(tmp / "depth/000000.png");
  ExpectCaptureError(tmp.str(), "depth", "no depth frames");
  fs::remove_all(tmp / "depth");
  ExpectCaptureError(tmp.str(), "depth", "missing");
}

TEST(OpenCapture, MalformedFramesCsv) {
  TempDir tmp;
  MakeValidCapture(tmp.str());
  WriteText(tmp / "frames.csv", "frame,timestamp_s\n000000,abc\n");
  ExpectCaptureError(tmp.str(), "frames.csv", "line 2");
  WriteText(tmp / "frames.csv", "name,timestamp_s\n000000,1\n");
  ExpectCaptureError(tmp.str(), "frames.csv", "no \"frame\" column");
}

}  // namespace
}  // namespace forsense3d
