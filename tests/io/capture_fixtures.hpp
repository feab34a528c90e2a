// Capture folders for the io tests: a valid one to break, and the check that opening and reading
// it fails with a CaptureError naming the file.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_folder.hpp"

namespace forsense3d::testing::capture {

namespace fs = std::filesystem;

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

inline std::string CaptureJson(const std::string& depth_fields) {
  return R"({"format": "forsense3d-capture/1", "sensor": "x", "depth": {)" + depth_fields + "}}";
}

inline const char* kGoodDepth =
    R"("width": 64, "height": 48, "fx": 50.0, "fy": 50.0, "cx": 32.0, "cy": 24.0, "depth_scale": 0.001)";

// A capture folder with capture.json and one 16-bit 64x48 frame.
inline void MakeValidCapture(const std::string& dir) {
  fs::create_directories(fs::path(dir) / "depth");
  WriteText(dir + "/capture.json", CaptureJson(kGoodDepth));
  cv::Mat m(48, 64, CV_16UC1, cv::Scalar(1500));
  cv::imwrite(dir + "/depth/000000.png", m);
}

// Expects OpenCapture + ReadDepthFrame of every frame to throw a CaptureError whose file ends
// with `file_suffix` and whose message contains `needle`.
inline void ExpectCaptureError(const std::string& dir,
                               const std::string& file_suffix,
                               const std::string& needle) {
  try {
    const Capture cap = OpenCapture(dir);
    for (size_t i = 0; i < cap.frames.size(); ++i) ReadDepthFrame(cap, i);
    FAIL() << "no error for " << dir;
  } catch (const CaptureError& e) {
    const std::string file = e.file();
    EXPECT_GE(file.size(), file_suffix.size());
    EXPECT_EQ(file.substr(file.size() - file_suffix.size()), file_suffix) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace forsense3d::testing::capture
