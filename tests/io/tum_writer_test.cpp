#include "forsense3d/io/tum_writer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <memory>

#include "../test_util.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/recording.hpp"

namespace forsense3d {
namespace {

namespace fs = std::filesystem;

TEST(TumWriter, ACaptureReadsBackThroughTheTumReader) {
  // The bundled D455 example (848x480: not one of TUM's cameras, so calibration.txt is
  // written), with poses and gravity per frame.
  const Capture cap =
      OpenCapture(std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single");
  testing::TempDir tmp;
  const TumWriteResult w = WriteTumFolder(cap, tmp / "tum", false);
  EXPECT_EQ(w.frames.written, static_cast<int>(cap.frames.size()));
  EXPECT_EQ(w.posed_frames, w.frames.written);
  EXPECT_EQ(w.gravity_frames, w.frames.written);
  EXPECT_TRUE(w.calibration);
  EXPECT_THROW(WriteTumFolder(cap, tmp / "tum", false), std::runtime_error);
  EXPECT_EQ(DetectRecordingFormat(tmp / "tum"), RecordingFormat::kTum);
  const Capture back = OpenRecording(tmp / "tum");
  EXPECT_TRUE(back.warnings.empty());
  ASSERT_EQ(back.frames.size(), cap.frames.size());
  EXPECT_EQ(back.info.depth.width_px, cap.info.depth.width_px);
  EXPECT_DOUBLE_EQ(back.info.depth.fx_px, cap.info.depth.fx_px);
  EXPECT_DOUBLE_EQ(back.info.depth.cy_px, cap.info.depth.cy_px);
  for (size_t i = 0; i < cap.frames.size(); ++i) {
    const DepthImage a = ReadDepthFrame(cap, i), b = ReadDepthFrame(back, i);
    ASSERT_EQ(a.depth_m.size(), b.depth_m.size());
    for (size_t j = 0; j < a.depth_m.size(); ++j)
      ASSERT_NEAR(a.depth_m[j], b.depth_m[j], 1e-4) << j;  // 0.2 mm units hold the mm exactly
    ASSERT_TRUE(back.Gravity(i) && cap.Gravity(i));
    EXPECT_TRUE(back.Gravity(i)->isApprox(cap.Gravity(i)->normalized(), 1e-9));
    ASSERT_TRUE(back.frames[i].world_from_camera);
    EXPECT_TRUE(back.frames[i].world_from_camera->rotation.isApprox(
        cap.frames[i].world_from_camera->rotation, 1e-9));
    EXPECT_TRUE(back.frames[i].world_from_camera->position_m.isApprox(
        cap.frames[i].world_from_camera->position_m, 1e-9));
  }
}

/// A 640x480 camera with colour registered to the depth, every frame a tilted plane.
class PlaneSource final : public FrameSource {
 public:
  DepthImage ReadDepth(size_t index) const override {
    DepthImage d(640, 480);
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) d.at(u, v) = 1.5f + 0.001f * u + 0.1f * index;
    return d;
  }
  RgbImage ReadRgb(size_t index) const override {
    RgbImage c(640, 480);
    for (size_t k = 0; k < c.rgb.size(); ++k) c.rgb[k] = static_cast<uint8_t>((k + index) % 251);
    return c;
  }
};

TEST(TumWriter, ATumCameraIsWrittenAsTumPublishesItAndFoundByTheFoldersName) {
  Capture cap;
  cap.info.depth = Intrinsics{640, 480, 520.9, 521.0, 325.1, 249.7};  // TUM's freiburg2
  cap.info.rgb = cap.info.depth;
  cap.source = std::make_shared<PlaneSource>();
  for (int i = 0; i < 3; ++i) {
    FrameInfo f;
    f.name = std::to_string(i);
    f.rgb_path = "colour";
    f.timestamp_s = 1311868164.363181 + i / 30.0;
    cap.frames.push_back(f);
  }
  testing::TempDir tmp;
  const std::string dir = tmp / "rgbd_dataset_freiburg2_pioneer";
  const TumWriteResult w = WriteTumFolder(cap, dir, false);
  EXPECT_FALSE(w.calibration);  // the reader finds them by the name
  EXPECT_FALSE(fs::exists(dir + "/calibration.txt"));
  EXPECT_FALSE(fs::exists(dir + "/groundtruth.txt"));  // no poses, no gravity
  EXPECT_FALSE(fs::exists(dir + "/accelerometer.txt"));
  EXPECT_EQ(w.colour_frames, 3);
  const Capture back = OpenRecording(dir);
  EXPECT_TRUE(back.warnings.empty());
  EXPECT_DOUBLE_EQ(back.info.depth.fx_px, 520.9);
  EXPECT_DOUBLE_EQ(back.info.depth.cx_px, 325.1);
  ASSERT_TRUE(back.info.rgb);
  EXPECT_EQ(back.info.rgb->width_px, 640);
  ASSERT_EQ(back.frames.size(), 3u);
  EXPECT_NEAR(*back.frames[2].timestamp_s, *cap.frames[2].timestamp_s, 1e-6);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(ReadDepthFrame(back, i).at(100, 7), 1.6f + 0.1f * i, 2e-4);
    const RgbImage a = cap.source->ReadRgb(i), b = ReadRgbFrame(back, i);
    EXPECT_EQ(a.rgb, b.rgb) << i;
  }
  // Under another name the same camera needs its calibration.txt.
  const TumWriteResult other = WriteTumFolder(cap, tmp / "elsewhere", false);
  EXPECT_TRUE(other.calibration);
  EXPECT_DOUBLE_EQ(OpenRecording(tmp / "elsewhere").info.depth.fy_px, 521.0);
}

}  // namespace
}  // namespace forsense3d
