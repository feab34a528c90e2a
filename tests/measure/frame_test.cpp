#include "forsense3d/measure/frame.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>

#include "forsense3d/measure/method_2d.hpp"
#include "forsense3d/synth/generate.hpp"

namespace forsense3d {
namespace {

constexpr double kDeg = M_PI / 180.0;

synth::Scene Cylinder(double diameter_m,
                      double surface_distance_m,
                      const char* sensor,
                      bool portrait = false) {
  synth::Scene s;
  synth::StemSpec st;
  st.dbh_m = diameter_m;
  st.taper_cm_per_m = 0.0;
  st.height_m = 12.0;
  s.stems.push_back(st);
  s.camera.sensor = sensor;
  s.camera.portrait = portrait;
  s.camera.distance_m = surface_distance_m + diameter_m / 2;
  s.noise.model = synth::NoiseSpec::Model::kNone;
  return s;
}

FrameMeasurement Measure(const synth::Scene& scene,
                         const FrameParams& params = {},
                         bool noisy = false) {
  const synth::CaptureSynthesizer synth(scene);
  const synth::SyntheticFrame f = synth.RenderFrame(0);
  return MeasureFrame(
      noisy ? f.depth : f.exact.depth, synth.intrinsics(), f.gravity_in_camera, params);
}

TEST(MeasureFrame, NoiseFreeUprightCylindersWithinOneMillimetre) {
  for (double d : {0.10, 0.30, 0.60, 0.90}) {
    for (double dist : {0.5, 1.0, 2.5, 5.0}) {
      SCOPED_TRACE(::testing::Message() << "d " << d << " m at " << dist << " m");
      const FrameMeasurement m = Measure(Cylinder(d, dist, "d455-848x480"));
      ASSERT_EQ(m.status, MeasureStatus::kOk) << m.status_detail;
      EXPECT_NEAR(100.0 * m.breast_height().diameter_m(), 100.0 * d, 0.1);
      EXPECT_NEAR(m.lean_deg, 0.0, 0.2);
    }
  }
}

TEST(MeasureFrame, NoiseFreeCylinderSeenByAnIphone) {
  const FrameMeasurement m = Measure(Cylinder(0.25, 1.0, "iphone-lidar", true));
  ASSERT_EQ(m.status, MeasureStatus::kOk) << m.status_detail;
  EXPECT_NEAR(100.0 * m.breast_height().diameter_m(), 25.0, 0.1);
  EXPECT_EQ(m.scan_axis, ScanAxis::kColumns);  // portrait: columns cross the stem
}

TEST(MeasureFrame, PixelEdgesSteadyTheWidthUnderTimeOfFlightNoise) {
  // 30 cm cylinders 4 m from an iPhone with its noise, 12 seeds: combining the circle's
  // tangents with the half-pixel edges (the default) errs less than the tangents alone.
  FrameParams tangents_only;
  tangents_only.section.width = SectionWidth::kTangents;
  double err_combined = 0.0, err_tangents = 0.0;
  int n = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    synth::Scene s = Cylinder(0.30, 4.0, "iphone-lidar", true);
    s.noise.model = synth::NoiseSpec::Model::kSensorDefault;
    s.seed = seed;
    const FrameMeasurement a = Measure(s, {}, true);
    const FrameMeasurement b = Measure(s, tangents_only, true);
    if (a.sections[1].status != MeasureStatus::kOk || b.sections[1].status != MeasureStatus::kOk)
      continue;
    err_combined += std::abs(100.0 * a.breast_height().diameter_m() - 30.0);
    err_tangents += std::abs(100.0 * b.breast_height().diameter_m() - 30.0);
    ++n;
  }
  ASSERT_GE(n, 8);
  EXPECT_LT(err_combined / n, err_tangents / n);
  EXPECT_LT(err_combined / n, 0.6);  // 0.41 cm when written, 1.01 with the tangents alone
}

TEST(MeasureFrame, CorrelatedDepthNoiseIsSeenInTheCircleResiduals) {
  // A 30 cm cylinder 2 m from an iPhone: with the noise smoothed over a pixel (neighbouring
  // pixels' errors correlated) the residuals' lag-one correlation is clearly positive, and the
  // tangents get less weight than under white noise of the same size (8 seeds).
  double rho_smooth = 0.0, rho_white = 0.0, w_smooth = 0.0, w_white = 0.0;
  int n = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    synth::Scene s = Cylinder(0.30, 2.0, "iphone-lidar", true);
    s.noise.model = synth::NoiseSpec::Model::kSensorDefault;
    s.seed = seed;
    const FrameMeasurement smooth = Measure(s, {}, true);
    s.noise.tof_smooth_px = 0.0;
    const FrameMeasurement white = Measure(s, {}, true);
    if (smooth.sections[1].status != MeasureStatus::kOk ||
        white.sections[1].status != MeasureStatus::kOk)
      continue;
    rho_smooth += smooth.breast_height().width.residual_correlation;
    rho_white += white.breast_height().width.residual_correlation;
    w_smooth += smooth.breast_height().width.tangent_weight;
    w_white += white.breast_height().width.tangent_weight;
    ++n;
  }
  ASSERT_GE(n, 6);
  EXPECT_GT(rho_smooth / n, 0.3);
  EXPECT_LT(rho_white / n, 0.15);
  EXPECT_LT(w_smooth / n, w_white / n);  // 0.65 vs 0.06 and 0.13 vs 0.35 when written
}

TEST(MeasureFrame, StraightnessIn3dSeesABowTowardsTheCamera) {
  // A 3 cm bow over 0.3-2.7 m towards a portrait D455 2.5 m away (the 2D centre line cannot see
  // it): the frame's 3D straightness comes within 0.02 of the truth, its sagitta within 1 cm,
  // and the sweep is towards the camera; noise-free, then with the sensor's noise.
  for (bool noisy : {false, true}) {
    synth::Scene s = Cylinder(0.30, 2.35, "d455-848x480", true);
    synth::SweepSpec bow;
    bow.amplitude_m = 0.03;
    bow.azimuth_deg = -90.0;  // towards the camera
    s.stems[0].sweeps.push_back(bow);
    s.noise.model =
        noisy ? synth::NoiseSpec::Model::kSensorDefault : synth::NoiseSpec::Model::kNone;
    const double truth = synth::CaptureSynthesizer(s).TreeTruths()[0].straightness_3d;
    const FrameMeasurement m = Measure(s, {}, noisy);
    ASSERT_EQ(m.form.status, MeasureStatus::kOk) << noisy << " " << ToString(m.form.status);
    EXPECT_NEAR(m.form.straightness, truth, 0.02) << noisy;
    EXPECT_NEAR(m.form.max_sagitta_m, 0.03, 0.01) << noisy;
    EXPECT_EQ(m.form.sweep_direction, SweepDirection::kTowards) << noisy;
    EXPECT_LT(truth, 0.92);
    EXPECT_GT(m.profile.num_ok, 30) << noisy;
    EXPECT_GT(m.profile.top_height_m, 2.7) << noisy;
    if (!noisy) {
      // The 2D method's centre line lies in the image: the bow does not move it.
      const synth::CaptureSynthesizer synth(s);
      const synth::SyntheticFrame f = synth.RenderFrame(0);
      const Method2dResult m2 =
          MeasureFrame2d(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
      ASSERT_EQ(m2.straightness_status, MeasureStatus::kOk);
      EXPECT_GT(m2.straightness, truth + 0.05);  // measured: 1.000 against the truth's 0.900
      std::printf("bow towards the camera, truth %.3f: 3d %.3f, 2d %.3f\n",
                  truth,
                  m.form.straightness,
                  m2.straightness);
    }
  }
}

TEST(MeasureFrame, LeaningCylinderNeedsTheRotation) {
  // 20 degrees towards the camera and 20 degrees sideways.
  synth::Scene s = Cylinder(0.30, 2.0, "d455-848x480", true);
  const double tx = std::tan(20.0 * kDeg), ty = std::tan(20.0 * kDeg);
  s.stems[0].lean_deg = std::atan(std::hypot(tx, ty)) / kDeg;
  s.stems[0].lean_azimuth_deg = std::atan2(-ty, tx) / kDeg;  // camera at -y
  const FrameMeasurement aligned = Measure(s);
  ASSERT_EQ(aligned.status, MeasureStatus::kOk) << aligned.status_detail;
  EXPECT_NEAR(aligned.lean_deg, s.stems[0].lean_deg, 0.5);
  // As much towards the camera as to its right: 45 degrees seen from the camera.
  EXPECT_NEAR(aligned.lean_azimuth_deg, 45.0, 3.0);
  ASSERT_EQ(aligned.form.status, MeasureStatus::kOk) << ToString(aligned.form.status);
  EXPECT_NEAR(aligned.form.lean_deg, s.stems[0].lean_deg, 1.0);
  EXPECT_NEAR(aligned.form.lean_azimuth_deg, 45.0, 5.0);
  ASSERT_TRUE(aligned.breast_height().ok());
  int measured = 0;
  for (int h = 0; h < 3; ++h) {
    if (!aligned.sections[h].ok()) continue;  // a height the leaning stem takes out of view
    EXPECT_NEAR(100.0 * aligned.sections[h].diameter_m(), 30.0, 0.2) << "height " << h;
    ++measured;
  }
  EXPECT_GE(measured, 2);
  FrameParams raw;
  raw.section.arc.align_to_trunk = false;
  const FrameMeasurement unrotated = Measure(s, raw);
  ASSERT_NE(unrotated.breast_height().diameter_m(), 0.0);
  // Without the rotation the section is an ellipse and the chord model misreads it.
  EXPECT_GT(std::abs(100.0 * unrotated.breast_height().diameter_m() - 30.0), 1.0);
}

TEST(MeasureFrame, RecoversGroundPlaneAndOrientation) {
  synth::Scene s = Cylinder(0.35, 2.0, "d455-848x480", true);
  s.stems[0].lean_deg = 8.0;
  s.stems[0].lean_azimuth_deg = 30.0;
  s.ground.slope_deg = 6.0;
  s.ground.slope_azimuth_deg = 120.0;
  s.camera.pitch_deg = 12.0;
  s.camera.roll_deg = -9.0;
  const synth::CaptureSynthesizer synth(s);
  const synth::SyntheticFrame f = synth.RenderFrame(0);
  const FrameMeasurement m = MeasureFrame(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
  ASSERT_EQ(m.status, MeasureStatus::kOk) << m.status_detail;
  // Ground normal within 0.5 degrees of the true slope normal.
  const double a = 6.0 * kDeg, az = 120.0 * kDeg;
  const Eigen::Vector3d n_world(
      -std::sin(a) * std::cos(az), -std::sin(a) * std::sin(az), std::cos(a));
  const Eigen::Vector3d n_cam = f.pose.world_from_camera.transpose() * n_world;
  EXPECT_LT(std::acos(std::min(1.0, m.ground.plane.normal_up.dot(n_cam))) / kDeg, 0.5);
  // Trunk axis within 0.5 degrees.
  const Eigen::Vector3d axis_cam =
      f.pose.world_from_camera.transpose() * synth.geometry().stems()[0].axis();
  EXPECT_LT(std::acos(std::min(1.0, m.orientation.axis_in_camera.dot(axis_cam))) / kDeg, 0.5);
  EXPECT_NEAR(m.lean_deg, 8.0, 0.5);
}

TEST(MeasureFrame, NoTrunkInView) {
  synth::Scene s = Cylinder(0.30, 2.0, "d455-848x480");
  s.camera.azimuth_deg = -90.0;
  s.stems[0].position_m = {0.0, 0.0};
  s.camera.position_m = Eigen::Vector3d(0.0, -2.0, 1.4);
  s.camera.yaw_deg = 0.0;  // looking along +x, past the stem
  const FrameMeasurement m = Measure(s);
  EXPECT_EQ(m.status, MeasureStatus::kNoTrunk) << ToString(m.status);
}

TEST(MeasureFrame, NoGroundInViewMeasuresFromTheSectionOnTheOpticalAxis) {
  // The camera 1.2 m above where the ground would be, pitched down 8 degrees: the optical axis
  // meets the stem's front about 0.14 m lower, which becomes breast height.
  synth::Scene s = Cylinder(0.30, 1.0, "d455-848x480");
  s.ground.enabled = false;
  s.camera.height_m = 1.2;
  s.camera.pitch_deg = -8.0;
  s.walls.push_back({Eigen::Vector3d(0.0, 4.0, 0.0), Eigen::Vector3d(0.0, -1.0, 0.0)});
  for (const bool with_gravity : {true, false}) {
    SCOPED_TRACE(with_gravity ? "gravity given" : "no gravity");
    const synth::CaptureSynthesizer synth(s);
    const synth::SyntheticFrame f = synth.RenderFrame(0);
    const FrameMeasurement m = MeasureFrame(
        f.exact.depth,
        synth.intrinsics(),
        with_gravity ? std::optional<Eigen::Vector3d>(f.gravity_in_camera) : std::nullopt);
    ASSERT_EQ(m.status, MeasureStatus::kOk) << m.status_detail;
    EXPECT_EQ(m.ground.status, MeasureStatus::kNoGround);
    EXPECT_EQ(m.height_reference, HeightReference::kCamera);
    EXPECT_EQ(m.gravity.origin, with_gravity ? GravityOrigin::kGiven : GravityOrigin::kStemAxis);
    EXPECT_NEAR(100.0 * m.breast_height().diameter_m(), 30.0, 0.15);
    // Breast height is where the optical axis meets the stem's surface.
    const Intrinsics& k = synth.intrinsics();
    const int u = static_cast<int>(std::lround(k.cx_px)),
              v = static_cast<int>(std::lround(k.cy_px));
    const Eigen::Vector3d on_axis = Deproject(k, u, v, f.exact.depth.at(u, v));
    EXPECT_NEAR(HeightAlongAxis(m.height_plane, m.orientation.axis_in_camera, on_axis), 1.4, 0.01);
    EXPECT_EQ(std::isnan(m.lean_deg), !with_gravity);
  }
}

TEST(MeasureFrame, ACloseUpOfTheFootTakesItsAxisFromTheVisibleSpan) {
  // A camera 0.45 m above the ground, 0.7 m from a 12 cm stem, pitched down 15 degrees: the
  // stem is seen up to about 0.8 m, below the 1.0-1.8 m stripes.
  synth::Scene s = Cylinder(0.12, 0.64, "d455-848x480", true);
  s.camera.height_m = 0.45;
  s.camera.pitch_deg = -15.0;
  s.stems[0].lean_deg = 3.0;
  s.stems[0].lean_azimuth_deg = 30.0;
  const FrameMeasurement m = Measure(s);
  ASSERT_EQ(m.orientation.status, MeasureStatus::kOk);
  EXPECT_TRUE(m.orientation.stripes_over_visible_span);
  EXPECT_NEAR(m.lean_deg, 3.0, 0.5);
  EXPECT_EQ(m.breast_height().status, MeasureStatus::kHeightOutOfView);
  ASSERT_EQ(m.sections[0].status, MeasureStatus::kOk);
  EXPECT_NEAR(100.0 * m.sections[0].diameter_m(), 12.0, 0.15);
}

TEST(MeasureFrame, ThinStemsAtCloseRange) {
  // 4 cm at 0.6 m and 6 cm at 1.2 m (some 28 and 21 pixels wide) on a D455.
  for (const auto& [d, dist] : {std::pair{0.04, 0.6}, std::pair{0.06, 1.2}}) {
    SCOPED_TRACE(::testing::Message() << d << " m at " << dist << " m");
    const FrameMeasurement m = Measure(Cylinder(d, dist, "d455-848x480", true));
    ASSERT_EQ(m.status, MeasureStatus::kOk) << m.status_detail;
    EXPECT_NEAR(100.0 * m.breast_height().diameter_m(), 100.0 * d, 0.15);
  }
}

TEST(MeasureFrame, AStemAFewPixelsWideIsTooNarrow) {
  // 5 cm at 1.2 m on the iPhone's 256x192 depth: about 8 pixels. Measured from the chord alone
  // (too few pixels for the circle to check it) ...
  const synth::Scene s = Cylinder(0.05, 1.2, "iphone-lidar", true);
  const FrameMeasurement chord_only = Measure(s);
  ASSERT_EQ(chord_only.status, MeasureStatus::kOk) << chord_only.status_detail;
  const double width_px = chord_only.breast_height().width.chord_width_px;
  EXPECT_LT(width_px, 10.0);
  EXPECT_NEAR(100.0 * chord_only.breast_height().diameter_m(), 5.0, 0.4);
  // ... and too narrow where the least width is above it.
  FrameParams p;
  p.section.min_width_px = p.section.min_circle_check_width_px = width_px + 1.0;
  const FrameMeasurement narrow = Measure(s, p);
  EXPECT_EQ(narrow.breast_height().status, MeasureStatus::kTooNarrow) << narrow.status_detail;
  EXPECT_EQ(narrow.status, MeasureStatus::kTooNarrow);
}

TEST(MeasureFrame, StemCutByTheFrameEdge) {
  // An 80 cm stem 0.6 m away, 30 degrees off the optical axis: one silhouette is outside the
  // image (the D455 sees 45 degrees either side), the ground beside the stem is in view.
  synth::Scene s = Cylinder(0.80, 0.6, "d455-848x480");
  s.camera.position_m = Eigen::Vector3d(0.0, -1.0, 1.4);
  s.camera.yaw_deg = 60.0;
  s.camera.pitch_deg = -10.0;
  const FrameMeasurement m = Measure(s);
  EXPECT_EQ(m.status, MeasureStatus::kStemCutByEdge) << ToString(m.status);
}

TEST(MeasureFrame, SensorTooClose) {
  synth::Scene s = Cylinder(0.30, 0.25, "d455-848x480", true);
  s.noise.model = synth::NoiseSpec::Model::kSensorDefault;  // inside the D455's 0.4 m range
  const FrameMeasurement m = Measure(s, {}, /*noisy=*/true);
  EXPECT_EQ(m.status, MeasureStatus::kTooClose) << ToString(m.status);
}

TEST(MeasureFrame, AFlaredFootIsMeasuredAtItsOwnHeight) {
  // Seen from 1.4 m, a scan line through the front of the stem at 0.3 m meets its silhouette
  // about 9 cm lower, where a flared foot is wider; the section must take each side's edge
  // where that edge is at 0.3 m (it read 1.3 cm wide before).
  for (const char* sensor : {"d455-848x480", "iphone-lidar"}) {
    synth::Scene s = Cylinder(0.30, 1.85, sensor, true);
    s.stems[0].taper_cm_per_m = 1.0;
    s.stems[0].flare.amplitude = 0.25;
    s.stems[0].flare.decay_height_m = 0.25;
    const FrameMeasurement m = Measure(s);
    ASSERT_EQ(m.status, MeasureStatus::kOk) << sensor;
    ASSERT_TRUE(m.sections[0].ok()) << sensor << ": " << ToString(m.sections[0].status);
    const synth::CaptureSynthesizer synth(s);
    const double truth_cm = 100.0 * synth.geometry().stems()[0].CaliperDiameter(0.3);
    EXPECT_NEAR(100.0 * m.sections[0].diameter_m(), truth_cm, 0.4) << sensor;
  }
}

TEST(MeasureFrame, HeightOutOfViewIsReportedNotInvented) {
  // An iPhone at 1.5 m sees about 0.4-2.4 m of the stem: 0.3 m and 2.7 m are out of view.
  const FrameMeasurement m = Measure(Cylinder(0.25, 1.4, "iphone-lidar", true));
  ASSERT_EQ(m.status, MeasureStatus::kOk);
  EXPECT_EQ(m.sections[0].status, MeasureStatus::kHeightOutOfView);
  EXPECT_EQ(m.sections[2].status, MeasureStatus::kHeightOutOfView);
  EXPECT_EQ(m.sections[0].diameter_m(), 0.0);
}

TEST(MeasureFrame, EmptyFrameHasNoData) {
  DepthImage d(848, 480);
  const FrameMeasurement m = MeasureFrame(d, Intrinsics{848, 480, 425, 425, 424, 240}, {});
  EXPECT_EQ(m.status, MeasureStatus::kNoData);
}

TEST(MeasureFrame, AFrameMovedInIsMeasuredAsTheSameFrameCopied) {
  synth::Scene s = Cylinder(0.30, 2.0, "d455-848x480");
  s.noise.model = synth::NoiseSpec::Model::kSensorDefault;
  const synth::CaptureSynthesizer synth(s);
  const synth::SyntheticFrame f = synth.RenderFrame(0);
  const FrameMeasurement copied =
      MeasureFrame(f.depth, synth.intrinsics(), f.gravity_in_camera, FrameParams{});
  DepthImage decoded = f.depth;
  const FrameMeasurement moved =
      MeasureFrame(std::move(decoded), synth.intrinsics(), f.gravity_in_camera, FrameParams{});
  ASSERT_EQ(copied.status, MeasureStatus::kOk) << copied.status_detail;
  EXPECT_EQ(moved.status, copied.status);
  ASSERT_EQ(moved.sections.size(), copied.sections.size());
  for (size_t k = 0; k < copied.sections.size(); ++k) {
    EXPECT_EQ(moved.sections[k].diameter_m(), copied.sections[k].diameter_m()) << k;
    EXPECT_EQ(moved.sections[k].circle.diameter_m, copied.sections[k].circle.diameter_m) << k;
  }
  EXPECT_EQ(moved.lean_deg, copied.lean_deg);
  EXPECT_EQ(moved.trunk.mask.data, copied.trunk.mask.data);
  EXPECT_EQ(moved.ground_region.num_pixels, copied.ground_region.num_pixels);
  ASSERT_EQ(moved.profile.sections.size(), copied.profile.sections.size());
  for (size_t k = 0; k < copied.profile.sections.size(); ++k)
    EXPECT_EQ(moved.profile.sections[k].diameter_m, copied.profile.sections[k].diameter_m) << k;
}

TEST(MeasureFrame, NoisyD455FrameIsCloseAndFlaggedOk) {
  synth::Scene s = Cylinder(0.30, 2.0, "d455-848x480", true);
  s.noise.model = synth::NoiseSpec::Model::kSensorDefault;
  s.stems[0].bark.amplitude_m = 0.002;
  const FrameMeasurement m = Measure(s, {}, true);
  ASSERT_EQ(m.status, MeasureStatus::kOk) << m.status_detail;
  EXPECT_NEAR(100.0 * m.breast_height().diameter_m(), 30.0, 1.0);
  EXPECT_TRUE(m.sections[1].circle.converged);
  EXPECT_GT(m.sections[1].circle.arc_coverage_deg, 120.0);
}

}  // namespace
}  // namespace forsense3d

namespace forsense3d {
namespace {

TEST(MeasureFrame, FarNoisyStemKeepsItsOrientation) {
  // At about 5 m the D455's centre points scatter by centimetres and 0.2 m stripes disagree;
  // the line through all of them still finds the axis.
  synth::Scene s = Cylinder(0.45, 4.8, "d455-848x480");
  s.noise.model = synth::NoiseSpec::Model::kSensorDefault;
  s.seed = 139;
  s.camera.pitch_deg = 10.0;
  s.camera.roll_deg = -12.0;
  const FrameMeasurement m = Measure(s, {}, /*noisy=*/true);
  ASSERT_EQ(m.orientation.status, MeasureStatus::kOk) << ToString(m.orientation.status);
  EXPECT_LT(m.lean_deg, 5.0);  // upright stem; noise at 5 m allows a few degrees
  ASSERT_EQ(m.status, MeasureStatus::kOk) << m.status_detail;
  EXPECT_NEAR(100.0 * m.breast_height().diameter_m(), 45.0, 2.0);
}

}  // namespace
}  // namespace forsense3d

namespace forsense3d {
namespace {

TEST(MeasureFrameTrees, EveryStemInViewIsMeasuredLeftToRight) {
  // Three stems side by side 3 m from a landscape D455 1280x720 (22, 30 and 38 cm), one more
  // half out of the image on the right: three measured, in order, each within 1 cm of its truth,
  // and the cut one flagged, not measured; noise-free, then with the sensor's noise.
  for (bool noisy : {false, true}) {
    synth::Scene s = Cylinder(0.30, 2.85, "d455-1280x720");
    s.stems[0].tree_id = 2;
    const double dbh[3] = {0.22, 0.30, 0.38};
    const double x[3] = {-1.1, 0.0, 1.15};
    s.stems.clear();
    for (int k = 0; k < 3; ++k) {
      synth::StemSpec st;
      st.tree_id = k + 1;
      st.dbh_m = dbh[k];
      st.taper_cm_per_m = 0.0;
      st.height_m = 12.0;
      st.position_m = Eigen::Vector2d(x[k], 0.0);
      s.stems.push_back(st);
    }
    synth::StemSpec cut;
    cut.tree_id = 4;
    cut.dbh_m = 0.3;
    cut.height_m = 12.0;
    cut.position_m = Eigen::Vector2d(3.55, 0.6);  // across the right border of the view
    s.stems.push_back(cut);
    s.camera.target_tree_id = 2;
    s.noise.model =
        noisy ? synth::NoiseSpec::Model::kSensorDefault : synth::NoiseSpec::Model::kNone;
    const synth::CaptureSynthesizer synth(s);
    const synth::SyntheticFrame f = synth.RenderFrame(0);
    const LiftedFrame lifted = LiftFrame(noisy ? f.depth : f.exact.depth, synth.intrinsics());
    const std::vector<FrameMeasurement> trees = MeasureFrameTrees(lifted, f.gravity_in_camera);
    std::vector<const FrameMeasurement*> ok;
    int cut_flagged = 0;
    for (const FrameMeasurement& m : trees) {
      if (m.status == MeasureStatus::kOk)
        ok.push_back(&m);
      else
        cut_flagged += m.status == MeasureStatus::kStemCutByEdge;
    }
    std::string seen;
    for (const FrameMeasurement& m : trees)
      seen += std::string(" ") + ToString(m.status) + " " +
              std::to_string(m.breast_height().diameter_m());
    ASSERT_EQ(ok.size(), 3u) << noisy << seen;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(ok[static_cast<size_t>(k)]->breast_height().diameter_m(), dbh[k], 0.01)
          << noisy << " stem " << k;
    EXPECT_EQ(cut_flagged, 1) << noisy;
    EXPECT_LE(trees.size(), 5u);  // no stem found twice
  }
  // A frame with no stem: one measurement saying so.
  synth::Scene empty = Cylinder(0.30, 2.0, "d455-848x480");
  empty.stems[0].position_m = Eigen::Vector2d(30.0, 30.0);  // far out of view
  empty.camera.position_m = Eigen::Vector3d(0.0, -2.0, 1.4);
  const synth::CaptureSynthesizer es(empty);
  const synth::SyntheticFrame ef = es.RenderFrame(0);
  const std::vector<FrameMeasurement> none =
      MeasureFrameTrees(LiftFrame(ef.exact.depth, es.intrinsics()), ef.gravity_in_camera);
  ASSERT_EQ(none.size(), 1u);
  EXPECT_NE(none[0].status, MeasureStatus::kOk);
}

}  // namespace
}  // namespace forsense3d
