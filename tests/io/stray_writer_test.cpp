#include "forsense3d/io/stray_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../test_util.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/recording.hpp"

namespace forsense3d {
namespace {

TEST(StrayWriter, ACaptureReadsBackThroughTheStrayScannerReader) {
  // The bundled iPhone example (256x192 depth, poses and gravity per frame).
  const Capture cap =
      OpenCapture(std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/iphone-single");
  ASSERT_TRUE(cap.frames.front().world_from_camera);
  testing::TempDir tmp;
  const StrayWriteResult w = WriteStrayScannerFolder(cap, tmp / "stray", false);
  EXPECT_EQ(w.frames.written, static_cast<int>(cap.frames.size()));
  EXPECT_TRUE(w.frames.skipped.empty());
  EXPECT_EQ(w.posed_frames, w.frames.written);
  EXPECT_THROW(WriteStrayScannerFolder(cap, tmp / "stray", false), std::runtime_error);
  EXPECT_EQ(DetectRecordingFormat(tmp / "stray"), RecordingFormat::kStrayScanner);
  const Capture back = OpenRecording(tmp / "stray");
  EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();  // rgb.mp4 gave the colour size
  ASSERT_EQ(back.frames.size(), cap.frames.size());
  EXPECT_NEAR(back.info.depth.fx_px, cap.info.depth.fx_px, 1e-9);
  EXPECT_NEAR(back.info.depth.fy_px, cap.info.depth.fy_px, 1e-9);
  EXPECT_NEAR(back.info.depth.cx_px, cap.info.depth.cx_px, 1e-9);
  EXPECT_NEAR(back.info.depth.cy_px, cap.info.depth.cy_px, 1e-9);
  for (size_t i = 0; i < cap.frames.size(); ++i) {
    const DepthImage a = ReadDepthFrame(cap, i), b = ReadDepthFrame(back, i);
    ASSERT_EQ(a.depth_m.size(), b.depth_m.size());
    for (size_t j = 0; j < a.depth_m.size(); j += 97)
      EXPECT_NEAR(a.depth_m[j], b.depth_m[j], 0.0006);
    // Gravity and poses: the same in the camera; the world turned to ARKit's y up.
    ASSERT_TRUE(back.Gravity(i) && cap.Gravity(i));
    EXPECT_TRUE(back.Gravity(i)->isApprox(cap.Gravity(i)->normalized(), 1e-6));
    ASSERT_TRUE(back.frames[i].world_from_camera);
    const CameraPoseInWorld& p = *back.frames[i].world_from_camera;
    EXPECT_TRUE(
        p.rotation.isApprox(w.arkit_from_world * cap.frames[i].world_from_camera->rotation, 1e-6));
    EXPECT_TRUE(p.position_m.isApprox(
        w.arkit_from_world * cap.frames[i].world_from_camera->position_m, 1e-6));
  }
  // Up (the synthetic world's z) is ARKit's y.
  EXPECT_TRUE(
      (w.arkit_from_world * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitY(), 1e-3));
}

}  // namespace
}  // namespace forsense3d
