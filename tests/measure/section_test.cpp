#include "forsense3d/measure/section.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "forsense3d/core/random.hpp"
#include "forsense3d/measure/orientation.hpp"
#include "synthetic_frame.hpp"

namespace forsense3d {
namespace {

TEST(MeasureSection, ExplainsTheChordOfAnUprightCylinder) {
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  const SectionResult r = testing::Section(p.get(), 1.4);
  ASSERT_EQ(r.status, MeasureStatus::kOk);
  EXPECT_NEAR(100.0 * r.diameter_m(), 30.0, 0.1);
  // p~ close to the ray model's mean arc depth, N_BH to the angular width f * 2T.
  const double t = 0.15 / std::sqrt(4.0 - 0.0225);
  EXPECT_NEAR(r.width.chord_width_px, 425.0 * 2.0 * t, 0.5);
  EXPECT_NEAR(100.0 * r.chord.mean_chord_depth_m,
              MeanArcDepth(30.0, 200.0 * (1.0 - 0.0225 / 4.0), ChordModel::kRayExact),
              0.3);
  EXPECT_LT(r.chord.initial_diameter_m, r.diameter_m());  // d~ underestimates (Eq. 23)
  EXPECT_NEAR(r.centre_distance_m(), 2.0, 0.005);
  EXPECT_NEAR(100.0 * r.circle.diameter_m, 30.0, 0.05);
  EXPECT_GT(r.circle.arc_coverage_deg, 130.0);  // pixel centres stop short of the tangents
  EXPECT_EQ(r.num_outliers, 0);
  ASSERT_FALSE(r.arc.points_in_section_m.empty());
  // Arc points in the turned section: centred on x = 0, in front of the centre at z = 2 m.
  double mean_x = 0.0;
  for (const auto& q : r.arc.points_in_section_m) mean_x += q.x();
  EXPECT_NEAR(mean_x / r.arc.points_in_section_m.size(), 0.0, 0.005);
  // The camera stands level at breast height 2 m in front of the axis: the section centre is
  // straight ahead on the optical axis, and the axis points up (-y).
  EXPECT_NEAR((r.centre_in_camera - Eigen::Vector3d(0, 0, 2.0)).norm(), 0.0, 0.005);
  EXPECT_NEAR((r.circle_centre_in_camera - Eigen::Vector3d(0, 0, 2.0)).norm(), 0.0, 0.005);
  EXPECT_GT(-r.axis_in_camera.y(), 0.999);
}

TEST(MeasureSection, PaperModelUnderestimatesOnPixelData) {
  // geometry-notes: the paper's forward model leaves a -0.2 to -0.4 cm bias on pixel data.
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 1.0, false));
  SectionParams paper;
  paper.model = ChordModel::kPaper;
  const SectionResult ray = testing::Section(p.get(), 1.4);
  const SectionResult pap = testing::Section(p.get(), 1.4, paper);
  ASSERT_EQ(ray.status, MeasureStatus::kOk);
  ASSERT_EQ(pap.status, MeasureStatus::kOk);
  EXPECT_NEAR(100.0 * ray.diameter_m(), 30.0, 0.1);
  EXPECT_LT(100.0 * pap.diameter_m() - 30.0, -0.15);
  EXPECT_GT(100.0 * pap.diameter_m() - 30.0, -0.5);
}

TEST(MeasureSection, NoisyDepthWithTheEstimatedAxis) {
  // A noisy D455 frame (stereo noise, flying pixels, dropout) of a 30 cm stem leaning 8
  // degrees, 2.5 m away: segmented and oriented as MeasureFrame chains the stages, the
  // section from the estimated axis and ground is ok and within 1 cm of the truth.
  synth::Scene s = testing::UprightStem(0.30, 2.5, false);
  s.noise.model = synth::NoiseSpec::Model::kStereo;
  s.stems[0].lean_deg = 8.0;
  s.stems[0].lean_azimuth_deg = 30.0;
  const testing::SyntheticLift f = testing::Lift(s, /*noisy=*/true);
  const testing::Segmented seg = testing::Segment(f);
  ASSERT_EQ(seg.trunk.status, MeasureStatus::kOk);
  const ScanAxis axis = ChooseScanAxis(f.gravity);
  const std::vector<ScanRun> runs = TrunkRuns(f.cloud, seg.trunk.mask.data, axis);
  const OrientationResult o =
      EstimateTrunkOrientation(f.cloud, runs, seg.plane.plane, f.gravity, axis);
  ASSERT_EQ(o.status, MeasureStatus::kOk);
  std::vector<float> heights(f.cloud.points_in_camera.size(),
                             std::numeric_limits<float>::quiet_NaN());
  for (size_t i = 0; i < heights.size(); ++i)
    if (seg.trunk.mask.data[i] && f.cloud.points_in_camera[i].z() > 0.0f)
      heights[i] = static_cast<float>(HeightAlongAxis(
          seg.plane.plane, o.axis_in_camera, f.cloud.points_in_camera[i].cast<double>()));
  SectionInput in;
  in.cloud = &f.cloud;
  in.trunk = &seg.trunk.mask;
  in.heights_m = &heights;
  in.runs = &runs;
  in.intrinsics = f.intrinsics;
  in.scan_axis = axis;
  in.frame = StemFrame::FromAxis(o.axis_in_camera);
  in.ground = seg.plane.plane;
  const SectionResult r = MeasureSection(in, 1.4);
  ASSERT_EQ(r.status, MeasureStatus::kOk) << ToString(r.status);
  EXPECT_NEAR(100.0 * r.diameter_m(), 30.0, 1.0);
  EXPECT_NEAR(100.0 * r.circle.diameter_m, 30.0, 3.0);
  EXPECT_GT(r.width.tangent_weight, 0.0);
  EXPECT_LT(r.width.tangent_weight, 1.0);
}

TEST(ChordCentreOfArc, FollowsTheAxisOfALeaningCylinderWithoutACircleFit) {
  // A 30 cm cylinder leaning 10 degrees sideways, 2.5 m away, noise-free, with the true axis:
  // the chord centres at 0.5-2.5 m lie on the axis within 5 mm, and their diameters within
  // a pixel's quantisation of the truth (the half-pixel width, no tangents).
  synth::Scene s = testing::UprightStem(0.30, 2.5, false);
  s.stems[0].lean_deg = 10.0;
  s.stems[0].lean_azimuth_deg = 0.0;
  auto p = testing::PrepareSection(s);
  const synth::CaptureSynthesizer synth(s);
  const Eigen::Matrix3d camera_from_world = p->f.frame.pose.world_from_camera.transpose();
  const synth::StemGeometry& stem = synth.geometry().stems()[0];
  int n = 0;
  for (double h = 0.5; h <= 2.5; h += 0.25) {
    const ArcCentre c = ChordCentreOfArc(GatherSectionArc(p->in, h),
                                         p->in.intrinsics,
                                         p->in.scan_axis,
                                         ChordLut::Default(ChordModel::kRayExact));
    if (c.status != MeasureStatus::kOk) continue;
    ++n;
    EXPECT_NEAR(100.0 * c.chord.diameter_m, 30.0, 0.6) << h;
    // Distance from the true axis (a line through the stem's centres).
    const Eigen::Vector3d a = camera_from_world * (stem.Centre(0.5) - p->f.frame.pose.position_m);
    const Eigen::Vector3d b = camera_from_world * (stem.Centre(2.5) - p->f.frame.pose.position_m);
    const Eigen::Vector3d dir = (b - a).normalized();
    const Eigen::Vector3d off = (c.centre_in_camera - a) - (c.centre_in_camera - a).dot(dir) * dir;
    EXPECT_LT(off.norm(), 0.005) << h;
  }
  EXPECT_GE(n, 7);
  // A height off the stem keeps the arc's status.
  EXPECT_EQ(ChordCentreOfArc(GatherSectionArc(p->in, 9.0),
                             p->in.intrinsics,
                             p->in.scan_axis,
                             ChordLut::Default(ChordModel::kRayExact))
                .status,
            MeasureStatus::kHeightOutOfView);
}

TEST(MeasureSection, AHeightOffTheMaskIsOutOfView) {
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  EXPECT_EQ(testing::Section(p.get(), 9.0).status, MeasureStatus::kHeightOutOfView);
}

TEST(MeasureSection, HalfAStemIsLowCoverage) {
  // Keep only the left half of the trunk mask: the arc spans half the visible angle, too little
  // for a circle to check the chord.
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  for (int v = 0; v < p->trunk.height_px; ++v)
    for (int u = p->trunk.width_px / 2; u < p->trunk.width_px; ++u)
      p->trunk.data[static_cast<size_t>(v) * p->trunk.width_px + u] = 0;
  const SectionResult r = testing::Section(p.get(), 1.4);
  EXPECT_EQ(r.status, MeasureStatus::kLowArcCoverage) << ToString(r.status);
  EXPECT_LT(r.circle.arc_coverage_deg, SectionParams{}.min_arc_coverage_deg);
}

TEST(MeasureSection, AnEdgeHiddenBySomethingNearerIsOccludedNotMeasured) {
  // A ball 1.2 m in front of the camera covers the stem's left edge around breast height.
  synth::Scene scene = testing::UprightStem(0.30, 2.5, false);
  synth::SphereSpec ball;
  ball.centre_m = Eigen::Vector3d(-0.08, -1.3, 1.4);  // in line with the edge (x/z = 0.15/2.5)
  ball.radius_m = 0.05;
  scene.blobs.push_back(ball);
  auto p = testing::PrepareSection(scene);
  const SectionResult bh = testing::Section(p.get(), 1.4);
  EXPECT_EQ(bh.status, MeasureStatus::kOccluded);
  EXPECT_GT(bh.arc.num_occluded_scanlines, 0);
  EXPECT_STREQ(ToString(bh.status), "occluded");
  // Lower down the edges are free again.
  const SectionResult low = testing::Section(p.get(), 0.9);
  EXPECT_EQ(low.status, MeasureStatus::kOk);
  EXPECT_NEAR(100.0 * low.diameter_m(), 30.0, 0.2);
  // The same ball behind the stem hides nothing.
  scene.blobs[0].centre_m.y() = 1.0;
  auto q = testing::PrepareSection(scene);
  const SectionResult behind = testing::Section(q.get(), 1.4);
  EXPECT_EQ(behind.status, MeasureStatus::kOk);
  EXPECT_EQ(behind.arc.num_occluded_scanlines, 0);
}

TEST(MeasureSection, TwoSurfacesInOneBandAreFlaggedNotMeasured) {
  // Every other image row around breast height pushed 30 cm back along its rays: the band
  // holds two surfaces, as where a stem forks. Neither the chord nor the circle is a section.
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  ASSERT_EQ(p->in.scan_axis, ScanAxis::kRows);
  OrganisedCloud& cloud = p->f.cloud;
  for (int v = 0; v < cloud.height_px; v += 2)
    for (int u = 0; u < cloud.width_px; ++u) {
      const size_t i = static_cast<size_t>(v) * cloud.width_px + u;
      Eigen::Vector3f& q = cloud.points_in_camera[i];
      if (std::isfinite(p->heights[i]) && std::abs(p->heights[i] - 1.4f) < 0.05f)
        q *= (q.z() + 0.3f) / q.z();
    }
  const SectionResult r = testing::Section(p.get(), 1.4);
  EXPECT_EQ(r.status, MeasureStatus::kFitDisagreement);
  EXPECT_GT(r.arc.num_scanlines, 2);
  SectionParams lax;
  lax.max_outlier_fraction = 1.0;
  // Without the rule the mixture passes both checks with a wrong diameter.
  const SectionResult loose = testing::Section(p.get(), 1.4, lax);
  EXPECT_EQ(loose.status, MeasureStatus::kOk);
  EXPECT_GT(std::abs(100.0 * loose.diameter_m() - 30.0), 3.0);
}

TEST(MeasureSection, FitsThePixelEdgesOverTheWindowAroundTheHeight) {
  // 30 cm stem at 3 m: the window of 10 pitches holds more lines than the 2 cm band, and the
  // noise-free diameter stays within 0.1 cm (the tangents are exact on clean data).
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 3.0, false));
  const SectionResult r = testing::Section(p.get(), 1.4);
  ASSERT_EQ(r.status, MeasureStatus::kOk);
  EXPECT_GT(r.width.num_edge_lines, 2 * r.arc.num_scanlines);
  EXPECT_GT(r.width.edge_sigma_px, 0.0);
  EXPECT_GT(r.width.tangent_weight, 0.0);
  EXPECT_LT(r.width.tangent_weight, 1.0);
  EXPECT_NEAR(100.0 * r.diameter_m(), 30.0, 0.1);
  for (SectionWidth w : {SectionWidth::kTangents, SectionWidth::kPixelEdges}) {
    SectionParams sp;
    sp.width = w;
    const SectionResult one = testing::Section(p.get(), 1.4, sp);
    ASSERT_EQ(one.status, MeasureStatus::kOk) << ToString(w);
    // The edges alone keep their quantisation here (an upright stem's edges cross no pixel
    // column): within 2.5 of their stated sigma.
    const double pixel_cm = 300.0 / p->in.intrinsics.fx_px;
    EXPECT_NEAR(100.0 * one.diameter_m(),
                30.0,
                w == SectionWidth::kTangents ? 0.1 : 2.5 * r.width.edge_sigma_px * pixel_cm)
        << ToString(w);
  }
  SectionParams band_only;
  band_only.arc.edge_window_pitches = 0.0;
  const SectionResult b = testing::Section(p.get(), 1.4, band_only);
  EXPECT_GT(b.width.num_edge_lines, 0);
  EXPECT_LE(b.width.num_edge_lines, b.arc.num_scanlines);
  EXPECT_EQ(ParseSectionWidth("pixel-edges"), SectionWidth::kPixelEdges);
  EXPECT_THROW(ParseSectionWidth("edges"), std::invalid_argument);
}

TEST(MeasureSection, EdgesCrossingPixelColumnsAverageTheirQuantisation) {
  // Portrait, the camera rolled 12 degrees: the stem's edges cross pixel columns over the
  // window, so the run edges alone come within 0.15 cm of the 30 cm truth at 3 m (a pixel is
  // 0.7 cm there), with the fit evaluated on the scan line of the height.
  synth::Scene scene = testing::UprightStem(0.30, 3.0, true);
  scene.camera.roll_deg = 12.0;
  auto p = testing::PrepareSection(scene);
  SectionParams edges;
  edges.width = SectionWidth::kPixelEdges;
  const SectionResult r = testing::Section(p.get(), 1.4, edges);
  ASSERT_EQ(r.status, MeasureStatus::kOk);
  EXPECT_GT(r.width.num_edge_lines, 10);
  EXPECT_LT(r.width.edge_sigma_px, 0.25);
  EXPECT_EQ(r.width.tangent_weight, 0.0);
  EXPECT_NEAR(100.0 * r.diameter_m(), 30.0, 0.15);
  EXPECT_EQ(testing::Section(p.get(), 1.4).status, MeasureStatus::kOk);
}

TEST(MeasureSection, ARunEndOnContinuousSurfaceIsNotAnEdge) {
  // The trunk mask stops two pixels short of the silhouette on one side (as at the stem's foot,
  // where the ground lies just behind it and the normals decide): those ends have no depth
  // jump beyond them, so the width comes from the tangents, not from the run edges.
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  const ScanGrid grid{p->in.scan_axis, p->f.cloud.width_px, p->f.cloud.height_px};
  for (const ScanRun& r : TrunkRuns(p->f.cloud, p->trunk.data, p->in.scan_axis))
    for (int s = r.first; s < r.first + 2; ++s) p->trunk.data[grid.Index(r.line, s)] = 0;
  const SectionResult r = testing::Section(p.get(), 1.4);
  ASSERT_EQ(r.status, MeasureStatus::kOk);
  EXPECT_EQ(r.arc.num_soft_scanlines, r.arc.num_scanlines);
  EXPECT_GT(r.width.tangent_weight, 0.99);
  SectionParams edges;
  edges.width = SectionWidth::kPixelEdges;
  const SectionResult e = testing::Section(p.get(), 1.4, edges);
  ASSERT_EQ(e.status, MeasureStatus::kOk);
  // Two pixels at 2 m are about 0.9 cm: the edges read that much narrow, the tangents do not.
  EXPECT_LT(100.0 * e.diameter_m(), 29.5);
  EXPECT_NEAR(100.0 * r.diameter_m(), 30.0, 0.2);
}

TEST(SectionParams, CheckRejectsBadValues) {
  SectionParams p;
  p.arc.band_half_height_m = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = SectionParams{};
  p.fit_tolerance_max_rel = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = SectionParams{};
  p.max_outlier_fraction = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = SectionParams{};
  p.arc.edge_window_pitches = -1.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = SectionParams{};
  p.arc.edge_window_max_half_height_m = 0.3;  // beyond the runs a section looks at
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

TEST(FitTolerance, LargestTermCappedAtHalfTheDiameter) {
  const SectionParams p;                                   // 2 cm, 10 %, 3 sigma, at most 50 %
  EXPECT_NEAR(FitTolerance(p, 0.10, 0.001), 0.02, 1e-12);  // the absolute term
  EXPECT_NEAR(FitTolerance(p, 0.40, 0.001), 0.04, 1e-12);  // 10 % of d
  EXPECT_NEAR(FitTolerance(p, 0.40, 0.02), 0.06, 1e-12);   // 3 standard errors
  // A circle too uncertain to check anything (two clusters at different depths, a fork)
  // does not let any chord through: the cap is half of d ...
  EXPECT_NEAR(FitTolerance(p, 0.166, 0.20), 0.083, 1e-12);
  // ... or the absolute tolerance for thin stems.
  EXPECT_NEAR(FitTolerance(p, 0.03, 0.20), 0.02, 1e-12);
  // Where every band line ends at a silhouette, an out-of-round section's 20 %.
  EXPECT_NEAR(FitTolerance(p, 0.40, 0.001, true), 0.08, 1e-12);
}

}  // namespace
}  // namespace forsense3d
