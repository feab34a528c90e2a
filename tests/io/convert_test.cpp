#include "forsense3d/io/convert.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/capture_writer.hpp"

namespace forsense3d {
namespace {

namespace fs = std::filesystem;

/// A three-frame capture whose middle frame's PNG is damaged.
Capture CaptureWithADamagedFrame(const std::string& dir) {
  CaptureInfo info;
  info.sensor = "test sensor";
  info.depth = testing::SmallIntrinsics();
  info.depth_scale_m = 0.001;
  {
    CaptureWriter w(dir, info, /*overwrite=*/true);
    for (int i = 0; i < 3; ++i) {
      const DepthImage d = testing::RampDepth(info.depth, 0.1f * static_cast<float>(i));
      FrameToWrite f;
      f.name = "00000" + std::to_string(i);
      f.depth = &d;
      f.timestamp_s = 0.1 * i;
      f.gravity_in_camera = Eigen::Vector3d(0.0, 1.0, 0.0);
      f.world_from_camera =
          CameraPoseInWorld{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.5 * i, 0.0, 0.0)};
      w.AddFrame(f);
    }
    w.Commit();
  }
  std::ofstream(dir + "/depth/000001.png", std::ios::binary | std::ios::trunc) << "not a png";
  return OpenCapture(dir);
}

TEST(ForEachReadableFrame, AFrameThatCannotBeReadIsNamedAndTheRestAreWritten) {
  testing::TempDir tmp;
  const Capture cap = CaptureWithADamagedFrame(tmp / "cap");
  std::vector<size_t> seen;
  std::vector<std::pair<int, int>> progress;
  const FramesWritten r = ForEachReadableFrame(
      cap,
      /*with_rgb=*/true,
      [&](const FrameForWriting& f) {
        seen.push_back(f.index);
        EXPECT_EQ(f.info, &cap.frames[f.index]);
        EXPECT_EQ(f.depth.width_px, cap.info.depth.width_px);
        EXPECT_FALSE(f.rgb.has_value());  // the capture has no colour
      },
      [&](int done, int total) { progress.emplace_back(done, total); });
  EXPECT_EQ(seen, (std::vector<size_t>{0, 2}));
  EXPECT_EQ(r.written, 2);
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_NE(r.skipped.front().find("000001.png"), std::string::npos) << r.skipped.front();
  EXPECT_TRUE(r.colour_left_out.empty());
  EXPECT_EQ(progress, (std::vector<std::pair<int, int>>{{1, 3}, {2, 3}, {3, 3}}));
}

TEST(WriteCaptureFolder, TheReadableFramesReadBackWithTheirTimesGravityAndPoses) {
  testing::TempDir tmp;
  const Capture cap = CaptureWithADamagedFrame(tmp / "cap");
  const FramesWritten r = WriteCaptureFolder(cap, tmp / "out", /*overwrite=*/false);
  EXPECT_EQ(r.written, 2);
  EXPECT_EQ(r.skipped.size(), 1u);
  const Capture back = OpenCapture(tmp / "out");
  ASSERT_EQ(back.frames.size(), 2u);
  EXPECT_EQ(back.frames[1].name, "000002");
  EXPECT_NEAR(back.frames[1].timestamp_s.value(), 0.2, 1e-9);
  ASSERT_TRUE(back.frames[1].world_from_camera);
  EXPECT_NEAR(back.frames[1].world_from_camera->position_m.x(), 1.0, 1e-9);
  ASSERT_TRUE(back.Gravity(1));
  EXPECT_TRUE(back.Gravity(1)->isApprox(Eigen::Vector3d(0.0, 1.0, 0.0), 1e-9));
  const DepthImage a = ReadDepthFrame(cap, 2), b = ReadDepthFrame(back, 1);
  EXPECT_EQ(a.depth_m, b.depth_m);
  // The output exists now: without overwrite it is refused, and left as it was.
  EXPECT_THROW(WriteCaptureFolder(cap, tmp / "out", /*overwrite=*/false), std::runtime_error);
  EXPECT_EQ(OpenCapture(tmp / "out").frames.size(), 2u);
}

TEST(WriteCaptureFolder, NothingIsWrittenWhenNoFrameCanBeRead) {
  testing::TempDir tmp;
  Capture cap = CaptureWithADamagedFrame(tmp / "cap");
  for (FrameInfo& f : cap.frames) f.depth_path = tmp / "missing.png";
  const FramesWritten r = WriteCaptureFolder(cap, tmp / "out", /*overwrite=*/false);
  EXPECT_EQ(r.written, 0);
  EXPECT_EQ(r.skipped.size(), 3u);
  EXPECT_FALSE(fs::exists(tmp / "out"));
}

TEST(ConvertLayout, EachLayoutReadsBackFromItsName) {
  for (ConvertLayout l : {ConvertLayout::kCapture, ConvertLayout::kBag, ConvertLayout::kStray})
    EXPECT_EQ(ParseConvertLayout(ToString(l)), l);
  EXPECT_THROW(ParseConvertLayout("ply"), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
