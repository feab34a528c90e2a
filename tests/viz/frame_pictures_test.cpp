#include "forsense3d/viz/frame_pictures.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../measure/synthetic_frame.hpp"
#include "../test_util.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/viz/headless.hpp"

namespace forsense3d::viz {
namespace {

bool Near(const cv::Vec3b& bgr, const unsigned char rgb[3], int tol) {
  return std::abs(bgr[2] - rgb[0]) <= tol && std::abs(bgr[1] - rgb[1]) <= tol &&
         std::abs(bgr[0] - rgb[2]) <= tol;
}

/// Share of the pixels in a (2r+1)^2 window around `at` for which `pred` holds.
template <typename Pred>
double Share(const cv::Mat& img, const Eigen::Vector2d& at, int r, Pred pred) {
  int n = 0, yes = 0;
  for (int y = static_cast<int>(at.y()) - r; y <= static_cast<int>(at.y()) + r; ++y)
    for (int x = static_cast<int>(at.x()) - r; x <= static_cast<int>(at.x()) + r; ++x) {
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      ++n;
      yes += pred(img.at<cv::Vec3b>(y, x));
    }
  return n ? static_cast<double>(yes) / n : 0.0;
}

class FramePictures : public ::testing::Test {
 protected:
  void SetUp() override {
    const DisplayStatus d = EnsureDisplay();
    ASSERT_TRUE(d.ok) << d.message;
    scene_ = testing::UprightStem(0.30, 2.5, true);
    scene_.stems[0].taper_cm_per_m = 1.0;
    scene_.noise.model = synth::NoiseSpec::Model::kSensorDefault;
    synth_ = std::make_unique<synth::CaptureSynthesizer>(scene_);
    frame_ = synth_->RenderFrame(0);
    lifted_ = LiftFrame(frame_.depth, synth_->intrinsics());
    m3_ = MeasureFrame(lifted_, frame_.gravity_in_camera);
    Method2dParams p;
    p.max_gap_px = 8;
    m2_ = MeasureFrame2d(frame_.depth, synth_->intrinsics(), frame_.gravity_in_camera, p);
    view_.name = "000000";
    view_.lifted = &lifted_;
    view_.measurement_3d = &m3_;
    view_.depth_2d = &frame_.depth;
    view_.intrinsics_2d = synth_->intrinsics();
    view_.measurement_2d = &m2_;
  }
  synth::Scene scene_;
  std::unique_ptr<synth::CaptureSynthesizer> synth_;
  synth::SyntheticFrame frame_;
  LiftedFrame lifted_;
  FrameMeasurement m3_;
  Method2dResult m2_;
  FrameView view_;
  testing::TempDir tmp_;
};

TEST_F(FramePictures, WritesEveryPicture) {
  ASSERT_EQ(m3_.status, MeasureStatus::kOk);
  const FramePicturesResult r = WriteFramePictures(view_, tmp_ / "pics");
  for (const char* f : {"scene_3d.png",
                        "arc_0.3m.png",
                        "arc_1.4m.png",
                        "arc_2.7m.png",
                        "masks.png",
                        "overlay_2d.png"})
    EXPECT_TRUE(std::filesystem::exists(tmp_ / (std::string("pics/") + f))) << f;
  EXPECT_EQ(r.files.size(), 6u);
  EXPECT_TRUE(r.skipped.empty());
  const cv::Mat arc = cv::imread(tmp_ / "pics/arc_1.4m.png");
  EXPECT_EQ(arc.cols, FramePicturesParams().chart_width_px);
  EXPECT_EQ(arc.rows, FramePicturesParams().chart_height_px);
}

TEST_F(FramePictures, SceneShowsTheTrunkWhereItIsAndTheGroundPatchBelow) {
  FramePicturesParams params;
  SceneAnchors anchors;
  int points = 0;
  WriteScene3dPng(view_, tmp_ / "scene.png", params, &anchors, &points);
  const cv::Mat img = cv::imread(tmp_ / "scene.png");
  ASSERT_EQ(img.cols, params.scene_width_px);
  EXPECT_GT(points, 100000);
  // The breast-height centre is inside the trunk: trunk-coloured points all around it.
  const Eigen::Vector2d& c = anchors.breast_height_centre_px;
  ASSERT_TRUE(c.x() > 0 && c.x() < img.cols && c.y() > 0 && c.y() < img.rows);
  EXPECT_GT(Share(img, c, 12, [](const cv::Vec3b& p) { return Near(p, Palette::kTrunk, 40); }),
            0.4);
  // Away from the stem, left and right of it, no trunk colour.
  for (double dx : {-250.0, 250.0})
    EXPECT_LT(Share(img,
                    c + Eigen::Vector2d(dx, 0),
                    12,
                    [](const cv::Vec3b& p) { return Near(p, Palette::kTrunk, 40); }),
              0.05);
  // The ground patch lies below the stem's middle in the picture, and looks green there.
  const Eigen::Vector2d& g = anchors.ground_patch_centre_px;
  EXPECT_GT(g.y(), c.y() + 50);
  EXPECT_GT(Share(img,
                  g + Eigen::Vector2d(0, 40),
                  12,
                  [](const cv::Vec3b& p) { return p[1] > p[2] + 15 && p[1] > p[0] + 10; }),
            0.5);
}

TEST_F(FramePictures, ARunawayCircleFitDoesNotHideTheScene) {
  // A circle fit that ran off to kilometres (an arc that is not one) is left out of the 3D
  // scene; drawn, its size set the depth range and the picture came out empty.
  ASSERT_FALSE(m3_.sections.empty());
  m3_.sections[0].circle.converged = true;
  m3_.sections[0].circle.diameter_m = 21000.0;
  m3_.sections[0].circle_centre_in_camera = Eigen::Vector3d(0.0, 0.0, 10000.0);
  SceneAnchors anchors;
  WriteScene3dPng(view_, tmp_ / "scene.png", FramePicturesParams(), &anchors, nullptr);
  const cv::Mat img = cv::imread(tmp_ / "scene.png");
  const Eigen::Vector2d& c = anchors.breast_height_centre_px;
  ASSERT_TRUE(c.x() > 0 && c.x() < img.cols && c.y() > 0 && c.y() < img.rows);
  EXPECT_GT(Share(img, c, 12, [](const cv::Vec3b& p) { return Near(p, Palette::kTrunk, 40); }),
            0.4);
}

TEST_F(FramePictures, OverlayCentreLineLiesOnTheStem) {
  ASSERT_EQ(m2_.straightness_status, MeasureStatus::kOk);
  WriteOverlay2dPng(frame_.depth, m2_, tmp_ / "overlay.png");
  const cv::Mat img = cv::imread(tmp_ / "overlay.png");
  const int scale = OverlayScale(frame_.depth);
  ASSERT_EQ(img.cols, m2_.view.cols() * scale);
  ASSERT_EQ(img.rows, m2_.view.rows() * scale);
  int yellow = 0, on_stem = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      if (!Near(img.at<cv::Vec3b>(y, x), Palette::kCentreLine, 0)) continue;
      ++yellow;
      const Eigen::Vector2d uv = m2_.view.ImagePoint(y / scale, x / scale);
      const size_t i =
          static_cast<size_t>(uv.y()) * frame_.exact.depth.width_px + static_cast<size_t>(uv.x());
      on_stem += frame_.exact.kind[i] == static_cast<uint8_t>(synth::HitKind::kStem);
    }
  EXPECT_GT(yellow, 200);
  EXPECT_GT(on_stem, 0.98 * yellow);
}

TEST_F(FramePictures, MasksShowTheTrunkMask) {
  WriteMasksPng(frame_.depth, m3_, tmp_ / "masks.png");
  const cv::Mat img = cv::imread(tmp_ / "masks.png");
  const int scale = OverlayScale(frame_.depth);
  int trunk = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) trunk += Near(img.at<cv::Vec3b>(y, x), Palette::kTrunk, 0);
  const double expected = static_cast<double>(m3_.trunk.mask.Count()) * scale * scale;
  EXPECT_NEAR(trunk, expected, 0.03 * expected);  // less what the seed marks and text cover
}

TEST_F(FramePictures, NothingToShowIsSaidNotDrawn) {
  FrameView v;
  v.name = "x";
  const FramePicturesResult r = WriteFramePictures(v, tmp_ / "none");
  EXPECT_TRUE(r.files.empty());
  EXPECT_EQ(r.skipped.size(), 2u);
}

}  // namespace
}  // namespace forsense3d::viz
