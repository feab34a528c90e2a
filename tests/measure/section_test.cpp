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

// Section input for a noise-free upright stem, with the true axis and ground.
struct Prepared {
  testing::LiftedFrame f;
  PixelMask trunk;
  std::vector<float> heights;
  SectionInput in;
};

std::unique_ptr<Prepared> Prepare(const synth::Scene& s) {
  auto p = std::make_unique<Prepared>();
  p->f = testing::Lift(s);
  const Eigen::Matrix3d camera_from_world = p->f.frame.pose.world_from_camera.transpose();
  const Eigen::Vector3d axis = camera_from_world * Eigen::Vector3d::UnitZ();
  Plane ground;
  ground.normal_up = axis;
  ground.offset_m = p->f.frame.pose.position_m.z();
  p->trunk = PixelMask(p->f.cloud.width_px, p->f.cloud.height_px);
  p->heights.assign(p->trunk.data.size(), std::numeric_limits<float>::quiet_NaN());
  for (size_t i = 0; i < p->trunk.data.size(); ++i)
    if (p->f.frame.exact.kind[i] == static_cast<uint8_t>(synth::HitKind::kStem)) {
      p->trunk.data[i] = 1;
      p->heights[i] = static_cast<float>(
          HeightAlongAxis(ground, axis, p->f.cloud.points_in_camera[i].cast<double>()));
    }
  p->in.cloud = &p->f.cloud;
  p->in.trunk = &p->trunk;
  p->in.heights_m = &p->heights;
  p->in.intrinsics = p->f.intrinsics;
  p->in.scan_axis = ChooseScanAxis(p->f.gravity);
  p->in.frame = StemFrame::FromAxis(axis);
  return p;
}

TEST(StemFrame, PutsTheAxisOnYAndTheViewOnZ) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -1.0, 0.3).normalized();
  const StemFrame f = StemFrame::FromAxis(axis);
  EXPECT_TRUE((f.stem_from_camera * axis).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_NEAR((f.stem_from_camera * Eigen::Vector3d::UnitZ()).x(), 0.0, 1e-12);
  EXPECT_NEAR(f.stem_from_camera.determinant(), 1.0, 1e-12);
}

TEST(MeasureSection, ExplainsTheChordOfAnUprightCylinder) {
  auto p = Prepare(testing::UprightStem(0.30, 2.0, false));
  const SectionResult r = MeasureSection(p->in, 1.4);
  ASSERT_EQ(r.status, MeasureStatus::kOk);
  EXPECT_NEAR(r.diameter_cm, 30.0, 0.1);
  // p~ close to the ray model's mean arc depth, N_BH to the angular width f * 2T.
  const double t = 0.15 / std::sqrt(4.0 - 0.0225);
  EXPECT_NEAR(r.chord_width_px, 425.0 * 2.0 * t, 0.5);
  EXPECT_NEAR(r.mean_chord_depth_cm,
              MeanArcDepth(30.0, 200.0 * (1.0 - 0.0225 / 4.0), ChordModel::kRayExact),
              0.3);
  EXPECT_LT(r.initial_diameter_cm, r.diameter_cm);  // d~ underestimates (Eq. 23)
  EXPECT_NEAR(r.centre_distance_m, 2.0, 0.005);
  EXPECT_NEAR(100.0 * r.circle.diameter_m, 30.0, 0.05);
  EXPECT_GT(r.circle.arc_coverage_deg, 130.0);  // pixel centres stop short of the tangents
  EXPECT_EQ(r.num_outliers, 0);
  ASSERT_FALSE(r.arc_points_m.empty());
  // Arc points in the turned section: centred on x = 0, in front of the centre at z = 2 m.
  double mean_x = 0.0;
  for (const auto& q : r.arc_points_m) mean_x += q.x();
  EXPECT_NEAR(mean_x / r.arc_points_m.size(), 0.0, 0.005);
  // The camera stands level at breast height 2 m in front of the axis: the section centre is
  // straight ahead on the optical axis, and the axis points up (-y).
  EXPECT_NEAR((r.centre_in_camera - Eigen::Vector3d(0, 0, 2.0)).norm(), 0.0, 0.005);
  EXPECT_NEAR((r.circle_centre_in_camera - Eigen::Vector3d(0, 0, 2.0)).norm(), 0.0, 0.005);
  EXPECT_GT(-r.axis_in_camera.y(), 0.999);
}

TEST(MeasureSection, PaperModelUnderestimatesOnPixelData) {
  // geometry-notes: the paper's forward model leaves a -0.2 to -0.4 cm bias on pixel data.
  auto p = Prepare(testing::UprightStem(0.30, 1.0, false));
  SectionParams paper;
  paper.model = ChordModel::kPaper;
  const SectionResult ray = MeasureSection(p->in, 1.4);
  const SectionResult pap = MeasureSection(p->in, 1.4, paper);
  ASSERT_EQ(ray.status, MeasureStatus::kOk);
  ASSERT_EQ(pap.status, MeasureStatus::kOk);
  EXPECT_NEAR(ray.diameter_cm, 30.0, 0.1);
  EXPECT_LT(pap.diameter_cm - 30.0, -0.15);
  EXPECT_GT(pap.diameter_cm - 30.0, -0.5);
}

TEST(MeasureSection, AHeightOffTheMaskIsOutOfView) {
  auto p = Prepare(testing::UprightStem(0.30, 2.0, false));
  EXPECT_EQ(MeasureSection(p->in, 9.0).status, MeasureStatus::kHeightOutOfView);
}

TEST(MeasureSection, HalfAStemIsLowCoverageOrCut) {
  // Keep only the left half of the trunk mask: the arc spans half the visible angle.
  auto p = Prepare(testing::UprightStem(0.30, 2.0, false));
  for (int v = 0; v < p->trunk.height_px; ++v)
    for (int u = p->trunk.width_px / 2; u < p->trunk.width_px; ++u)
      p->trunk.data[static_cast<size_t>(v) * p->trunk.width_px + u] = 0;
  const SectionResult r = MeasureSection(p->in, 1.4);
  EXPECT_NE(r.status, MeasureStatus::kOk);
}

TEST(MeasureSection, AnEdgeHiddenBySomethingNearerIsOccludedNotMeasured) {
  // A ball 1.2 m in front of the camera covers the stem's left edge around breast height.
  synth::Scene scene = testing::UprightStem(0.30, 2.5, false);
  synth::SphereSpec ball;
  ball.centre_m = Eigen::Vector3d(-0.08, -1.3, 1.4);  // in line with the edge (x/z = 0.15/2.5)
  ball.radius_m = 0.05;
  scene.blobs.push_back(ball);
  auto p = Prepare(scene);
  const SectionResult bh = MeasureSection(p->in, 1.4);
  EXPECT_EQ(bh.status, MeasureStatus::kOccluded);
  EXPECT_GT(bh.num_occluded_scanlines, 0);
  EXPECT_STREQ(ToString(bh.status), "occluded");
  // Lower down the edges are free again.
  const SectionResult low = MeasureSection(p->in, 0.9);
  EXPECT_EQ(low.status, MeasureStatus::kOk);
  EXPECT_NEAR(low.diameter_cm, 30.0, 0.2);
  // The same ball behind the stem hides nothing.
  scene.blobs[0].centre_m.y() = 1.0;
  auto q = Prepare(scene);
  const SectionResult behind = MeasureSection(q->in, 1.4);
  EXPECT_EQ(behind.status, MeasureStatus::kOk);
  EXPECT_EQ(behind.num_occluded_scanlines, 0);
}

TEST(MeasureSection, TwoSurfacesInOneBandAreFlaggedNotMeasured) {
  // Every other image row around breast height pushed 30 cm back along its rays: the band
  // holds two surfaces, as where a stem forks. Neither the chord nor the circle is a section.
  auto p = Prepare(testing::UprightStem(0.30, 2.0, false));
  ASSERT_EQ(p->in.scan_axis, ScanAxis::kRows);
  OrganisedCloud& cloud = p->f.cloud;
  for (int v = 0; v < cloud.height_px; v += 2)
    for (int u = 0; u < cloud.width_px; ++u) {
      const size_t i = static_cast<size_t>(v) * cloud.width_px + u;
      Eigen::Vector3f& q = cloud.points_in_camera[i];
      if (std::isfinite(p->heights[i]) && std::abs(p->heights[i] - 1.4f) < 0.05f)
        q *= (q.z() + 0.3f) / q.z();
    }
  const SectionResult r = MeasureSection(p->in, 1.4);
  EXPECT_EQ(r.status, MeasureStatus::kFitDisagreement);
  EXPECT_GT(r.num_scanlines, 2);
  SectionParams lax;
  lax.max_outlier_fraction = 1.0;
  // Without the rule the mixture passes both checks with a wrong diameter.
  const SectionResult loose = MeasureSection(p->in, 1.4, lax);
  EXPECT_EQ(loose.status, MeasureStatus::kOk);
  EXPECT_GT(std::abs(loose.diameter_cm - 30.0), 3.0);
}

TEST(FitEdgeLine, SlantedQuantisedEdgesAverageWithinTheirStatedError) {
  // A straight edge u(line) = u0 + b line seen as half-pixel edges floor(u) + 0.5 on 16
  // lines, over 2000 seeded draws per slope: the fitted position's RMS error stays within the
  // mean stated sigma, and falls well below one line's sqrt(1/12) once the edge crosses
  // pixel columns.
  Random rng(7);
  for (double columns : {0.0, 0.5, 1.0, 2.0, 4.0}) {
    double ss = 0.0, sigma_sum = 0.0;
    const int trials = 2000, n = 16;
    for (int t = 0; t < trials; ++t) {
      const double u0 = rng.Uniform(10.0, 11.0);
      const double b = (rng.Uniform() < 0.5 ? -1.0 : 1.0) * columns / (n - 1);
      std::vector<double> lines, pos;
      for (int i = 0; i < n; ++i) {
        lines.push_back(i);
        pos.push_back(std::floor(u0 + b * i) + 0.5);
      }
      // Half the draws at the window's centre, half near its end (the slope's error adds).
      const double line0 = t % 2 ? 7.5 : 1.0;
      const EdgeLine e = FitEdgeLine(lines, pos, line0);
      ASSERT_TRUE(e.ok);
      ss += std::pow(e.at_px - (u0 + b * line0), 2);
      sigma_sum += e.sigma_px;
    }
    const double rms = std::sqrt(ss / trials), sigma = sigma_sum / trials;
    EXPECT_LT(rms, 1.1 * sigma) << columns << " columns";
    if (columns >= 2.0) EXPECT_LT(rms, 0.15) << columns << " columns";
    if (columns == 0.0) EXPECT_NEAR(rms, std::sqrt(1.0 / 12.0), 0.02);
  }
}

TEST(FitEdgeLine, DropsALineOffTheEdgeAndNeedsThreeLines) {
  std::vector<double> lines, pos;
  for (int i = 0; i < 10; ++i) {
    lines.push_back(i);
    pos.push_back(20.5 + 0.3 * i);
  }
  pos[4] += 5.0;  // a knot
  const EdgeLine e = FitEdgeLine(lines, pos, 4.0);
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.num_lines, 9);
  EXPECT_NEAR(e.at_px, 21.7, 1e-9);
  EXPECT_FALSE(FitEdgeLine({1.0, 2.0}, {3.0, 3.0}, 1.5).ok);
  EXPECT_FALSE(FitEdgeLine({1.0, 1.0, 1.0}, {3.0, 4.0, 5.0}, 1.0).ok);  // all on one line
}

TEST(MeasureSection, FitsThePixelEdgesOverTheWindowAroundTheHeight) {
  // 30 cm stem at 3 m: the window of 10 pitches holds more lines than the 2 cm band, and the
  // noise-free diameter stays within 0.1 cm (the tangents are exact on clean data).
  auto p = Prepare(testing::UprightStem(0.30, 3.0, false));
  const SectionResult r = MeasureSection(p->in, 1.4);
  ASSERT_EQ(r.status, MeasureStatus::kOk);
  EXPECT_GT(r.num_edge_lines, 2 * r.num_scanlines);
  EXPECT_GT(r.edge_sigma_px, 0.0);
  EXPECT_GT(r.tangent_weight, 0.0);
  EXPECT_LT(r.tangent_weight, 1.0);
  EXPECT_NEAR(r.diameter_cm, 30.0, 0.1);
  for (SectionWidth w : {SectionWidth::kTangents, SectionWidth::kPixelEdges}) {
    SectionParams sp;
    sp.width = w;
    const SectionResult one = MeasureSection(p->in, 1.4, sp);
    ASSERT_EQ(one.status, MeasureStatus::kOk) << ToString(w);
    // The edges alone keep their quantisation here (an upright stem's edges cross no pixel
    // column): within 2.5 of their stated sigma.
    const double pixel_cm = 300.0 / p->in.intrinsics.fx_px;
    EXPECT_NEAR(one.diameter_cm,
                30.0,
                w == SectionWidth::kTangents ? 0.1 : 2.5 * r.edge_sigma_px * pixel_cm)
        << ToString(w);
  }
  SectionParams band_only;
  band_only.edge_window_pitches = 0.0;
  const SectionResult b = MeasureSection(p->in, 1.4, band_only);
  EXPECT_GT(b.num_edge_lines, 0);
  EXPECT_LE(b.num_edge_lines, b.num_scanlines);
  EXPECT_EQ(ParseSectionWidth("pixel-edges"), SectionWidth::kPixelEdges);
  EXPECT_THROW(ParseSectionWidth("edges"), std::invalid_argument);
}

TEST(MeasureSection, EdgesCrossingPixelColumnsAverageTheirQuantisation) {
  // Portrait, the camera rolled 12 degrees: the stem's edges cross pixel columns over the
  // window, so the run edges alone come within 0.15 cm of the 30 cm truth at 3 m (a pixel is
  // 0.7 cm there), with the fit evaluated on the scan line of the height.
  synth::Scene scene = testing::UprightStem(0.30, 3.0, true);
  scene.camera.roll_deg = 12.0;
  auto p = Prepare(scene);
  SectionParams edges;
  edges.width = SectionWidth::kPixelEdges;
  const SectionResult r = MeasureSection(p->in, 1.4, edges);
  ASSERT_EQ(r.status, MeasureStatus::kOk);
  EXPECT_GT(r.num_edge_lines, 10);
  EXPECT_LT(r.edge_sigma_px, 0.25);
  EXPECT_EQ(r.tangent_weight, 0.0);
  EXPECT_NEAR(r.diameter_cm, 30.0, 0.15);
  EXPECT_EQ(MeasureSection(p->in, 1.4).status, MeasureStatus::kOk);
}

TEST(MeasureSection, ARunEndOnContinuousSurfaceIsNotAnEdge) {
  // The trunk mask stops two pixels short of the silhouette on one side (as at the stem's foot,
  // where the ground lies just behind it and the normals decide): those ends have no depth
  // jump beyond them, so the width comes from the tangents, not from the run edges.
  auto p = Prepare(testing::UprightStem(0.30, 2.0, false));
  const ScanGrid grid{p->in.scan_axis, p->f.cloud.width_px, p->f.cloud.height_px};
  for (const ScanRun& r : TrunkRuns(p->f.cloud, p->trunk.data, p->in.scan_axis))
    for (int s = r.first; s < r.first + 2; ++s) p->trunk.data[grid.Index(r.line, s)] = 0;
  const SectionResult r = MeasureSection(p->in, 1.4);
  ASSERT_EQ(r.status, MeasureStatus::kOk);
  EXPECT_EQ(r.num_soft_scanlines, r.num_scanlines);
  EXPECT_GT(r.tangent_weight, 0.99);
  SectionParams edges;
  edges.width = SectionWidth::kPixelEdges;
  const SectionResult e = MeasureSection(p->in, 1.4, edges);
  ASSERT_EQ(e.status, MeasureStatus::kOk);
  // Two pixels at 2 m are about 0.9 cm: the edges read that much narrow, the tangents do not.
  EXPECT_LT(e.diameter_cm, 29.5);
  EXPECT_NEAR(r.diameter_cm, 30.0, 0.2);
}

TEST(SectionParams, CheckRejectsBadValues) {
  SectionParams p;
  p.band_half_height_m = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = SectionParams{};
  p.fit_tolerance_max_rel = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = SectionParams{};
  p.max_outlier_fraction = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = SectionParams{};
  p.edge_window_pitches = -1.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = SectionParams{};
  p.edge_window_max_half_height_m = 0.3;  // beyond the runs a section looks at
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

TEST(FitTolerance, LargestTermCappedAtHalfTheDiameter) {
  const SectionParams p;                              // 2 cm, 10 %, 3 sigma, at most 50 %
  EXPECT_DOUBLE_EQ(FitTolerance(p, 10.0, 0.1), 2.0);  // the absolute term
  EXPECT_DOUBLE_EQ(FitTolerance(p, 40.0, 0.1), 4.0);  // 10 % of d
  EXPECT_DOUBLE_EQ(FitTolerance(p, 40.0, 2.0), 6.0);  // 3 standard errors
  // A circle too uncertain to check anything (two clusters at different depths, a fork)
  // does not let any chord through: the cap is half of d ...
  EXPECT_DOUBLE_EQ(FitTolerance(p, 16.6, 20.0), 8.3);
  // ... or the absolute tolerance for thin stems.
  EXPECT_DOUBLE_EQ(FitTolerance(p, 3.0, 20.0), 2.0);
}

}  // namespace
}  // namespace forsense3d
