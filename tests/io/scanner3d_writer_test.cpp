#include "forsense3d/io/scanner3d_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "../test_util.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/recording.hpp"

namespace forsense3d {
namespace {

namespace fs = std::filesystem;

TEST(Scanner3dWriter, ACaptureReadsBackThroughThe3dScannerAppReader) {
  // The bundled iPhone example (256x192 depth, its colour camera 1920x1440, poses per frame).
  const Capture cap =
      OpenCapture(std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/iphone-single");
  ASSERT_TRUE(cap.info.rgb);
  testing::TempDir tmp;
  Scanner3dWriteParams params;
  params.gps_origin_deg = std::array<double, 2>{47.5, 8.7};
  const Scanner3dWriteResult w = WriteScanner3dFolder(cap, tmp / "scan", false, params);
  EXPECT_EQ(w.frames.written, static_cast<int>(cap.frames.size()));
  EXPECT_EQ(w.posed_frames, w.frames.written);
  EXPECT_EQ(w.gps_frames, w.frames.written);
  EXPECT_THROW(WriteScanner3dFolder(cap, tmp / "scan", false), std::runtime_error);
  EXPECT_TRUE(fs::exists(tmp / "scan/frame_00000.jpg"));  // every third frame
  EXPECT_FALSE(fs::exists(tmp / "scan/frame_00001.jpg"));
  EXPECT_EQ(DetectRecordingFormat(tmp / "scan"), RecordingFormat::kScanner3d);
  const Capture back = OpenRecording(tmp / "scan");
  EXPECT_EQ(FormatDescription(back), "3D Scanner App folder");
  EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();
  ASSERT_EQ(back.frames.size(), cap.frames.size());
  // The intrinsics scaled back to the depth map, and the colour camera's as they were.
  EXPECT_NEAR(back.info.depth.fx_px, cap.info.depth.fx_px, 1e-9);
  EXPECT_NEAR(back.info.depth.cx_px, cap.info.depth.cx_px, 1e-9);
  EXPECT_NEAR(back.info.depth.cy_px, cap.info.depth.cy_px, 1e-9);
  ASSERT_TRUE(back.info.rgb);
  EXPECT_EQ(back.info.rgb->width_px, cap.info.rgb->width_px);
  EXPECT_NEAR(back.info.rgb->fy_px, cap.info.rgb->fy_px, 1e-9);
  EXPECT_FALSE(back.frames[0].rgb_path.empty());
  EXPECT_EQ(ReadRgbFrame(back, 0).width_px, 1920);
  EXPECT_TRUE(back.frames[1].rgb_path.empty());
  ASSERT_EQ(back.gps_track.size(), cap.frames.size());
  for (size_t i = 0; i < cap.frames.size(); ++i) {
    const DepthImage a = ReadDepthFrame(cap, i), b = ReadDepthFrame(back, i);
    ASSERT_EQ(a.depth_m.size(), b.depth_m.size());
    for (size_t j = 0; j < a.depth_m.size(); ++j) ASSERT_NEAR(a.depth_m[j], b.depth_m[j], 1e-6);
    // Gravity and poses: the same in the camera; the world turned to ARKit's y up.
    ASSERT_TRUE(back.Gravity(i) && cap.Gravity(i));
    EXPECT_TRUE(back.Gravity(i)->isApprox(cap.Gravity(i)->normalized(), 1e-6));
    ASSERT_TRUE(back.frames[i].world_from_camera);
    const CameraPoseInWorld& p = *back.frames[i].world_from_camera;
    const CameraPoseInWorld& q = *cap.frames[i].world_from_camera;
    EXPECT_TRUE(p.rotation.isApprox(w.arkit_from_world * q.rotation, 1e-9));
    EXPECT_TRUE(p.position_m.isApprox(w.arkit_from_world * q.position_m, 1e-9));
    EXPECT_NEAR(*back.frames[i].timestamp_s, *cap.frames[i].timestamp_s, 1e-9);
    // GPS: the world's x east and y north of the origin (6371008.8 m the Earth's radius).
    const double deg = M_PI / 180.0;
    EXPECT_NEAR(back.gps_track[i].latitude_deg, 47.5 + q.position_m.y() / 6371008.8 / deg, 1e-12);
    EXPECT_NEAR(back.gps_track[i].longitude_deg,
                8.7 + q.position_m.x() / (6371008.8 * std::cos(47.5 * deg)) / deg,
                1e-12);
  }
}

TEST(Scanner3dWriter, ADamagedFrameFileCostsItsPoseAndSaysSo) {
  const Capture cap =
      OpenCapture(std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/iphone-single");
  testing::TempDir tmp;
  WriteScanner3dFolder(cap, tmp / "scan", false);
  std::ofstream(tmp / "scan/frame_00001.json") << "{\"intrinsics\": [1452, 0,";
  const Capture back = OpenRecording(tmp / "scan");
  ASSERT_EQ(back.frames.size(), 3u);
  EXPECT_FALSE(back.frames[1].world_from_camera);
  EXPECT_TRUE(back.frames[2].world_from_camera);
  ASSERT_FALSE(back.warnings.empty());
  EXPECT_NE(back.warnings[0].find("frame_00001.json"), std::string::npos) << back.warnings[0];
  EXPECT_TRUE(back.gps_track.empty());  // written without GPS
  // No frame file gives intrinsics: an error naming the folder.
  for (const char* f : {"frame_00000.json", "frame_00002.json"})
    std::ofstream(tmp / (std::string("scan/") + f)) << "{\"time\": 1.0}";
  EXPECT_THROW(OpenRecording(tmp / "scan"), CaptureError);
  // A frame without its depth map is no frame.
  fs::remove(tmp / "scan/depth_00001.png");
  WriteScanner3dFolder(cap, tmp / "scan2", false);
  fs::remove(tmp / "scan2/depth_00001.png");
  EXPECT_EQ(OpenRecording(tmp / "scan2").frames.size(), 2u);
}

}  // namespace
}  // namespace forsense3d
