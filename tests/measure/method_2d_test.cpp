#include "forsense3d/measure/method_2d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"
#include "synthetic_frame.hpp"

namespace forsense3d {
namespace {

TEST(DiameterEq1, HandComputedValues) {
  // 2 sqrt(4 * 0.0225 / (4 - 0.0225)) = 0.300847...
  EXPECT_NEAR(DiameterEq1(2.0, 0.15), 0.3008473, 1e-6);
  // a = 1, b = 0.6: 2 sqrt(0.36 / 0.64) = 1.5
  EXPECT_NEAR(DiameterEq1(1.0, 0.6), 1.5, 1e-12);
  EXPECT_TRUE(std::isnan(DiameterEq1(0.5, 0.5)));
  EXPECT_TRUE(std::isnan(DiameterEq1(0.4, 0.5)));
  EXPECT_TRUE(std::isnan(DiameterEq1(1.0, 0.0)));
}

TEST(DiameterEq1, ExactForTrueTangentPoints) {
  // A circle of radius r whose centre is L from the camera: the tangent length is
  // a = sqrt(L^2 - r^2) and the half chord between the tangent points b = r a / L.
  for (double r : {0.05, 0.15, 0.4})
    for (double l : {0.6, 2.0, 5.0}) {
      const double a = std::sqrt(l * l - r * r), b = r * a / l;
      EXPECT_NEAR(DiameterEq1(a, b), 2.0 * r, 1e-12) << r << " " << l;
    }
}

TEST(UprightView, GravityChoosesTheDownAxis) {
  using D = UprightView::Down;
  EXPECT_EQ(UprightView::Choose(std::nullopt, 8, 6).down, D::kPlusV);
  EXPECT_EQ(UprightView::Choose(Eigen::Vector3d(0.1, 0.9, 0.3), 8, 6).down, D::kPlusV);
  EXPECT_EQ(UprightView::Choose(Eigen::Vector3d(0.1, -0.9, 0.3), 8, 6).down, D::kMinusV);
  EXPECT_EQ(UprightView::Choose(Eigen::Vector3d(0.9, 0.2, 0.0), 8, 6).down, D::kPlusU);
  EXPECT_EQ(UprightView::Choose(Eigen::Vector3d(-0.9, 0.2, 0.0), 8, 6).down, D::kMinusU);
  EXPECT_EQ(UprightView::Choose(Eigen::Vector3d(0.0, 0.0, 1.0), 8, 6).down, D::kPlusV);
}

TEST(UprightView, RowsRunDownAndColumnsRightInEveryOrientation) {
  // Image 8 x 6. Moving down a row moves along gravity; moving right a column turns gravity
  // by +90 degrees (x right, y down in the upright picture).
  const struct {
    Eigen::Vector3d g;
    Eigen::Vector2d down, right;
  } cases[] = {{{0, 1, 0}, {0, 1}, {1, 0}},
               {{0, -1, 0}, {0, -1}, {-1, 0}},
               {{1, 0, 0}, {1, 0}, {0, -1}},
               {{-1, 0, 0}, {-1, 0}, {0, 1}}};
  for (const auto& c : cases) {
    const UprightView v = UprightView::Choose(c.g, 8, 6);
    EXPECT_EQ(v.rows() * v.cols(), 48);
    EXPECT_TRUE((v.ImagePoint(1, 0) - v.ImagePoint(0, 0)).isApprox(c.down));
    EXPECT_TRUE((v.ImagePoint(0, 1) - v.ImagePoint(0, 0)).isApprox(c.right));
    // Every upright pixel lands inside the image.
    for (int r = 0; r < v.rows(); ++r)
      for (int col = 0; col < v.cols(); ++col) {
        const Eigen::Vector2d p = v.ImagePoint(r, col);
        EXPECT_TRUE(p.x() >= 0 && p.x() <= 7 && p.y() >= 0 && p.y() <= 5);
        EXPECT_TRUE(v.UprightPoint(p.x(), p.y()).isApprox(Eigen::Vector2d(r, col)));
      }
  }
}

/// Height above the (flat) ground of the stem pixel at upright (row, col) of frame 0.
double HeightAtPixel(const synth::CaptureSynthesizer& synth,
                     const synth::SyntheticFrame& f,
                     const UprightView& view,
                     int row,
                     double col) {
  const Eigen::Vector2d uv = view.ImagePoint(row, std::round(col));
  const int u = static_cast<int>(uv.x()), v = static_cast<int>(uv.y());
  const double z = f.exact.depth.at(u, v);
  const Eigen::Vector3d p = Deproject(synth.intrinsics(), u, v, z);
  const synth::CameraPose pose = synth.Pose(0);
  return (pose.position_m + pose.world_from_camera * p).z();
}

TEST(MeasureFrame2d, UprightCylinderLevelCameraAtBreastHeight) {
  // The ForSense paper's setup: a D455 streaming 1280 x 720, held level at breast height 2-3 m
  // away.
  for (bool portrait : {true, false})
    for (double distance : {2.0, 2.5}) {
      synth::Scene scene = testing::UprightStem(0.30, distance, portrait);
      scene.camera.sensor = "d455-1280x720";
      const synth::CaptureSynthesizer synth(scene);
      const synth::SyntheticFrame f = synth.RenderFrame(0);
      const Method2dResult m =
          MeasureFrame2d(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
      SCOPED_TRACE(::testing::Message() << "portrait " << portrait << " distance " << distance);
      ASSERT_EQ(m.status, MeasureStatus::kOk) << m.status_detail;
      EXPECT_NEAR(m.sections[1].row.diameter_cm, 30.0, 0.3);
      EXPECT_NEAR(m.stem_distance_m, distance - 0.15, 0.01);
      // The middle row is breast height, and the 0.3 / 2.7 m rows are found from the
      // pixel-to-metre scale of the middle row.
      for (size_t i = 0; i < 3; ++i) {
        const Section2d& s = m.sections[i];
        if (s.status == MeasureStatus::kHeightOutOfView) continue;
        ASSERT_EQ(s.status, MeasureStatus::kOk) << i;
        EXPECT_NEAR(
            HeightAtPixel(synth, f, m.view, s.row.row, s.row.midpoint_col), s.height_m, 0.02)
            << i;
        EXPECT_NEAR(s.row.diameter_cm, 30.0, 0.6) << i;
      }
      if (portrait) EXPECT_EQ(m.sections[0].status, MeasureStatus::kOk);
      if (portrait) EXPECT_EQ(m.sections[2].status, MeasureStatus::kOk);
    }
}

TEST(MeasureFrame2d, NoiseFreeErrorIsPixelQuantisationPlusEdgeDepth) {
  // Without noise the 2D diameter is off by where the true edges fall inside their pixels
  // (up to half a pixel each side) and by the edge pixels' depth, which lies in front of the
  // tangent points: b shrinks by about sqrt(r / (f L)).
  for (double distance : {1.5, 2.0, 3.0, 4.0}) {
    synth::Scene scene = testing::UprightStem(0.30, distance, true);
    const synth::CaptureSynthesizer synth(scene);
    const synth::SyntheticFrame f = synth.RenderFrame(0);
    const Method2dResult m = MeasureFrame2d(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
    ASSERT_EQ(m.status, MeasureStatus::kOk);
    const double f_px = synth.intrinsics().fx_px;
    const double pixel_cm = 100.0 * distance / f_px;
    const double edge_depth_cm = 30.0 * std::sqrt(0.15 / (f_px * distance));
    const double err = m.sections[1].row.diameter_cm - 30.0;
    EXPECT_LT(err, pixel_cm) << distance;
    EXPECT_GT(err, -pixel_cm - 2.0 * edge_depth_cm) << distance;
  }
}

TEST(MeasureFrame2d, StraightStemIsStraight) {
  for (bool noisy : {false, true}) {
    synth::Scene scene = testing::UprightStem(0.30, 2.5, true);
    scene.stems[0].taper_cm_per_m = 1.0;
    if (noisy) scene.noise.model = synth::NoiseSpec::Model::kSensorDefault;
    const synth::CaptureSynthesizer synth(scene);
    const synth::SyntheticFrame f = synth.RenderFrame(0);
    // Sensor dropout holes split the strictly continuous runs of the paper; bridging them is
    // the option for noisy depth.
    Method2dParams p;
    p.max_gap_px = noisy ? 8 : 0;
    const Method2dResult m =
        MeasureFrame2d(noisy ? f.depth : f.exact.depth, synth.intrinsics(), f.gravity_in_camera, p);
    ASSERT_EQ(m.straightness_status, MeasureStatus::kOk) << noisy;
    EXPECT_GE(m.straightness, 0.98) << noisy;
    EXPECT_GT(m.num_centre_rows, 100);
  }
}

TEST(MeasureFrame2d, SidewaysBowGivesTheAnalyticStraightness) {
  // A bow A sin(pi (h - 0.3) / 2.4) across the line of sight: MD = A at h = 1.5 m, where the
  // untapered stem is 30 cm thick, so straightness = 1 - A / 0.30.
  for (double amplitude : {0.02, 0.05}) {
    synth::Scene scene = testing::UprightStem(0.30, 2.5, true);
    synth::SweepSpec bow;
    bow.amplitude_m = amplitude;
    bow.azimuth_deg = 0.0;  // the camera looks along +y: the bow is along x, sideways
    scene.stems[0].sweeps.push_back(bow);
    const synth::CaptureSynthesizer synth(scene);
    const synth::SyntheticFrame f = synth.RenderFrame(0);
    const Method2dResult m = MeasureFrame2d(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
    ASSERT_EQ(m.straightness_status, MeasureStatus::kOk);
    const double analytic = 1.0 - amplitude / 0.30;
    EXPECT_NEAR(m.straightness, analytic, 0.02) << amplitude;
    EXPECT_NEAR(synth.TreeTruths()[0].straightness_3d, analytic, 1e-3);
    EXPECT_NEAR(m.md_m, amplitude, 0.005);
  }
}

TEST(MeasureFrame2d, BowTowardsTheCameraIsInvisibleTo2d) {
  // The 2D centre line cannot see a displacement along the line of sight (the ForSense paper's own
  // stated limitation): a 5 cm bow towards the camera still reads as straight.
  synth::Scene scene = testing::UprightStem(0.30, 2.5, true);
  synth::SweepSpec bow;
  bow.amplitude_m = 0.05;
  bow.azimuth_deg = -90.0;  // towards the camera
  scene.stems[0].sweeps.push_back(bow);
  const synth::CaptureSynthesizer synth(scene);
  const synth::SyntheticFrame f = synth.RenderFrame(0);
  const Method2dResult m = MeasureFrame2d(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
  ASSERT_EQ(m.straightness_status, MeasureStatus::kOk);
  EXPECT_GT(m.straightness, 0.97);
  EXPECT_LT(synth.TreeTruths()[0].straightness_3d, 0.85);
}

TEST(MeasureFrame2d, PresetsShowTheLevelCameraAssumption) {
  // rolled-camera: rows cut the stem obliquely, so the width grows by 1 / cos(15 deg) over
  // the same scene seen level.
  {
    double dbh[2] = {0, 0};
    for (int rolled = 0; rolled < 2; ++rolled) {
      synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("rolled-camera").json);
      if (!rolled) scene.camera.roll_deg = 0.0;
      const synth::CaptureSynthesizer synth(scene);
      const synth::SyntheticFrame f = synth.RenderFrame(0);
      const Method2dResult m =
          MeasureFrame2d(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
      ASSERT_EQ(m.status, MeasureStatus::kOk);
      dbh[rolled] = m.sections[1].row.diameter_cm;
    }
    EXPECT_NEAR(dbh[1] / dbh[0], 1.0 / std::cos(15.0 * M_PI / 180.0), 0.015);
  }
  // pitched-down-camera: the middle row, taken as 1.4 m, shows the stem far lower.
  {
    const synth::CaptureSynthesizer synth(
        synth::ParseSceneJson(synth::ScenePresetByName("pitched-down-camera").json));
    const synth::SyntheticFrame f = synth.RenderFrame(0);
    const Method2dResult m = MeasureFrame2d(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
    ASSERT_EQ(m.status, MeasureStatus::kOk);
    const Row2d& r = m.sections[1].row;
    EXPECT_LT(HeightAtPixel(synth, f, m.view, r.row, r.midpoint_col), 1.4 - 0.4);
  }
}

TEST(MeasureFrame2d, SectionsOutsideTheImageAreReported) {
  // Landscape D455 at 1.2 m sees about +/- 0.6 m around breast height.
  synth::Scene scene = testing::UprightStem(0.20, 1.2, false);
  const synth::CaptureSynthesizer synth(scene);
  const synth::SyntheticFrame f = synth.RenderFrame(0);
  const Method2dResult m = MeasureFrame2d(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
  EXPECT_EQ(m.status, MeasureStatus::kOk);
  EXPECT_EQ(m.sections[0].status, MeasureStatus::kHeightOutOfView);
  EXPECT_EQ(m.sections[2].status, MeasureStatus::kHeightOutOfView);
  EXPECT_EQ(m.straightness_status, MeasureStatus::kHeightOutOfView);
}

TEST(MeasureFrame2d, StemWiderThanTheCropIsFlaggedOrRejected) {
  // A 60 cm stem 0.9 m away fills more than the middle half of a portrait D455 frame. The
  // paper's method measures the run between the crop edges all the same (too small).
  synth::Scene scene = testing::UprightStem(0.60, 0.9, true);
  const synth::CaptureSynthesizer synth(scene);
  const synth::SyntheticFrame f = synth.RenderFrame(0);
  Method2dResult m = MeasureFrame2d(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
  EXPECT_EQ(m.status, MeasureStatus::kOk);
  EXPECT_TRUE(m.sections[1].row.cut_by_crop);
  EXPECT_LT(m.sections[1].row.diameter_cm, 50.0);
  EXPECT_NE(m.status_detail.find("edge of the searched columns"), std::string::npos);
  Method2dParams p;
  p.reject_cut_runs = true;
  m = MeasureFrame2d(f.exact.depth, synth.intrinsics(), f.gravity_in_camera, p);
  EXPECT_EQ(m.status, MeasureStatus::kStemCutByEdge);
}

/// The frame turned by 90 degrees clockwise k times, with its intrinsics and gravity.
struct Turned {
  DepthImage depth;
  Intrinsics k;
  Eigen::Vector3d gravity;
};
Turned TurnClockwise(const Turned& in) {
  // (u, v) -> (H - 1 - v, u); camera x' = -y, y' = x.
  const int w = in.depth.width_px, h = in.depth.height_px;
  Turned out{DepthImage(h, w), in.k, {-in.gravity.y(), in.gravity.x(), in.gravity.z()}};
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) out.depth.at(h - 1 - v, u) = in.depth.at(u, v);
  out.k = {h, w, in.k.fy_px, in.k.fx_px, h - 1 - in.k.cy_px, in.k.cx_px};
  return out;
}

TEST(MeasureFrame2d, SameResultInEveryImageOrientation) {
  synth::Scene scene = testing::UprightStem(0.30, 2.5, false);
  scene.camera.roll_deg = 3.0;  // not symmetric under the turns
  const synth::CaptureSynthesizer synth(scene);
  const synth::SyntheticFrame f = synth.RenderFrame(0);
  Turned t{f.exact.depth, synth.intrinsics(), f.gravity_in_camera};
  const Method2dResult ref = MeasureFrame2d(t.depth, t.k, t.gravity);
  ASSERT_EQ(ref.status, MeasureStatus::kOk);
  std::set<UprightView::Down> seen;
  for (int turn = 1; turn < 4; ++turn) {
    t = TurnClockwise(t);
    const Method2dResult m = MeasureFrame2d(t.depth, t.k, t.gravity);
    seen.insert(m.view.down);
    ASSERT_EQ(m.status, MeasureStatus::kOk) << turn;
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(m.sections[i].status, ref.sections[i].status) << turn;
      EXPECT_EQ(m.sections[i].row.row, ref.sections[i].row.row) << turn;
      EXPECT_EQ(m.sections[i].row.first_col, ref.sections[i].row.first_col) << turn;
      EXPECT_EQ(m.sections[i].row.last_col, ref.sections[i].row.last_col) << turn;
      EXPECT_NEAR(m.sections[i].row.diameter_cm, ref.sections[i].row.diameter_cm, 1e-6) << turn;
    }
  }
  EXPECT_EQ(seen.size(), 3u);  // -u, -v and +u, besides the reference's +v
  EXPECT_EQ(seen.count(UprightView::Down::kPlusV), 0u);
}

TEST(MeasureFrame2d, EmptyFrameHasNoTrunk) {
  const Intrinsics k{64, 48, 50, 50, 31.5, 23.5};
  const Method2dResult m = MeasureFrame2d(DepthImage(64, 48), k, std::nullopt);
  EXPECT_EQ(m.status, MeasureStatus::kNoTrunk);
  EXPECT_FALSE(m.status_detail.empty());
}

TEST(MeasureFrame2d, PicksTheRunNearestTheCentre) {
  // Two vertical bars at the same depth: the one nearer the centre column is the stem.
  const Intrinsics k{100, 60, 80, 80, 49.5, 29.5};
  DepthImage d(100, 60);
  for (int v = 0; v < 60; ++v) {
    for (int u = 44; u <= 56; ++u) d.at(u, v) = 2.0f;  // centre bar, 13 px
    for (int u = 30; u <= 40; ++u) d.at(u, v) = 2.0f;  // a second bar, inside the crop
  }
  const Method2dResult m = MeasureFrame2d(d, k, std::nullopt);
  ASSERT_EQ(m.sections[1].status, MeasureStatus::kOk);
  EXPECT_EQ(m.sections[1].row.first_col, 44);
  EXPECT_EQ(m.sections[1].row.last_col, 56);
  // b is half the distance between the outer pixel sides: 13 px at 2 m with f = 80.
  EXPECT_NEAR(m.sections[1].row.b_m, 0.5 * 13 * 2.0 / 80.0, 1e-3);
}

TEST(MeasureFrame2d, GapsWithoutDepthEndARunUnlessBridged) {
  const Intrinsics k{100, 60, 80, 80, 49.5, 29.5};
  DepthImage d(100, 60);
  for (int v = 0; v < 60; ++v)
    for (int u = 40; u <= 60; ++u) d.at(u, v) = u >= 52 && u <= 54 ? 0.0f : 2.0f;
  Method2dResult m = MeasureFrame2d(d, k, std::nullopt);
  EXPECT_EQ(m.sections[1].row.first_col, 40);
  EXPECT_EQ(m.sections[1].row.last_col, 51);
  Method2dParams p;
  p.max_gap_px = 3;
  m = MeasureFrame2d(d, k, std::nullopt, p);
  EXPECT_EQ(m.sections[1].row.first_col, 40);
  EXPECT_EQ(m.sections[1].row.last_col, 60);
  p.max_gap_px = 2;
  m = MeasureFrame2d(d, k, std::nullopt, p);
  EXPECT_EQ(m.sections[1].row.last_col, 51);
}

TEST(MeasureFrame2d, DepthCutoffDropsFarAndNearPixels) {
  const Intrinsics k{100, 60, 80, 80, 49.5, 29.5};
  DepthImage d(100, 60, 2.6f);  // background 30% further than the stem: cut off
  for (int v = 0; v < 60; ++v)
    for (int u = 44; u <= 56; ++u) d.at(u, v) = 2.0f;
  Method2dResult m = MeasureFrame2d(d, k, std::nullopt);
  ASSERT_EQ(m.status, MeasureStatus::kOk);
  EXPECT_EQ(m.sections[1].row.last_col - m.sections[1].row.first_col + 1, 13);
  EXPECT_NEAR(m.cutoff_far_m, 2.5, 1e-6);
  // Background only 20% further is kept: the run fills the crop.
  for (float& z : d.depth_m)
    if (z > 2.1f) z = 2.4f;
  m = MeasureFrame2d(d, k, std::nullopt);
  EXPECT_TRUE(m.sections[1].row.cut_by_crop);
  EXPECT_EQ(m.sections[1].row.last_col - m.sections[1].row.first_col + 1, 50);
}

TEST(Method2dParams, CheckNamesTheBadField) {
  Method2dParams p;
  p.crop_fraction = 0.0;
  try {
    p.Check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("crop_fraction"), std::string::npos);
  }
}

}  // namespace
}  // namespace forsense3d
