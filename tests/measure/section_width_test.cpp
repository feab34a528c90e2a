#include "forsense3d/measure/section_width.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "forsense3d/core/random.hpp"
#include "synthetic_frame.hpp"

namespace forsense3d {
namespace {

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

TEST(SectionWidth, NamesRoundTrip) {
  for (SectionWidth w :
       {SectionWidth::kTangents, SectionWidth::kPixelEdges, SectionWidth::kCombined})
    EXPECT_EQ(ParseSectionWidth(ToString(w)), w);
  EXPECT_THROW(ParseSectionWidth("edges"), std::invalid_argument);
}

TEST(MeanWidthTan, IsTheChordOverItsDepthAboutTheBearing) {
  // A line whose edges lie 0.1 rad either side of a bearing of 0.2 rad.
  LineTangents t;
  t.lo_rad = {0.1};
  t.hi_rad = {0.3};
  EXPECT_NEAR(MeanWidthTan(t, 0.2), 2.0 * std::tan(0.1), 1e-12);
  t.lo_rad.push_back(0.0);
  t.hi_rad.push_back(0.4);
  EXPECT_NEAR(MeanWidthTan(t, 0.2), std::tan(0.1) + std::tan(0.2), 1e-12);
}

TEST(FitTangentsToCircle, GivesTheExactTangentsOfTheArcsCircle) {
  // Noise-free upright 30 cm stem at 2 m: the tangents from the true circle through the
  // outermost arc points are the circle's own, half-width asin(0.15 / 2) either side.
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  const SectionArc arc = GatherSectionArc(p->in, 1.4);
  ASSERT_EQ(arc.status, MeasureStatus::kOk);
  LineTangents t = HalfPixelTangents(arc);
  const double half_pixel = MeanWidthTan(t, arc.centre_bearing_rad);
  const std::vector<uint8_t> keep(arc.points_in_stem_m.size(), 1);
  FitTangentsToCircle(arc, Eigen::Vector2d(0.0, 2.0), keep, &t);
  const double exact = 2.0 * std::tan(std::asin(0.15 / 2.0));
  EXPECT_NEAR(MeanWidthTan(t, arc.centre_bearing_rad), exact, 2e-4);
  // The half-pixel edges are off by up to half a pixel per side.
  EXPECT_NEAR(half_pixel, exact, 1.0 / p->in.intrinsics.fx_px);
}

TEST(MeasurePixelEdgeWidth, AgreesWithTheBandAndStatesItsError) {
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 3.0, false));
  const SectionArc arc = GatherSectionArc(p->in, 1.4);
  ASSERT_EQ(arc.status, MeasureStatus::kOk);
  const PixelEdgeWidth w = MeasurePixelEdgeWidth(arc, p->in.intrinsics, p->in.scan_axis);
  ASSERT_TRUE(w.window_fit);
  EXPECT_GT(w.num_lines, arc.num_scanlines);
  EXPECT_GT(w.sigma_px, 0.0);
  EXPECT_LE(std::abs(w.width_tan - w.band_width_tan) * p->in.intrinsics.fx_px,
            1.0 + 3.0 * w.sigma_px);
  // The paper's pixel count over the focal length is the same width within a pixel.
  EXPECT_NEAR(PixelCountWidthTan(arc, p->in.intrinsics, p->in.scan_axis) * p->in.intrinsics.fx_px,
              w.band_width_tan * p->in.intrinsics.fx_px,
              1.0);
}

TEST(CombineWidths, WeighsByInverseVariance) {
  SectionArc arc;
  arc.lines.resize(4);
  CircleFitResult circle;
  circle.diameter_sigma_m = 0.002;  // at 2 m: 1e-3 in tan, 1 px at f = 1000
  PixelEdgeWidth pixel;
  pixel.width_tan = 0.16;
  pixel.num_lines = 10;
  pixel.sigma_px = 1.0;  // equal standard errors: the mean
  WidthCombination c = CombineWidths(0.15, pixel, arc, circle, 0.0, 2.0, 1000.0);
  EXPECT_NEAR(c.tangent_weight, 0.5, 1e-9);
  EXPECT_NEAR(c.width_tan, 0.155, 1e-9);
  EXPECT_NEAR(c.tangent_sigma_px, 1.0, 1e-9);
  // Correlated residuals inflate the tangents' error by sqrt((1 + rho) / (1 - rho)).
  c = CombineWidths(0.15, pixel, arc, circle, 0.6, 2.0, 1000.0);
  EXPECT_NEAR(c.tangent_sigma_px, 2.0, 1e-9);
  EXPECT_NEAR(c.tangent_weight, 0.2, 1e-9);
  // Most band lines ending softly: the pixel edges carry no weight.
  arc.num_soft_scanlines = 3;
  c = CombineWidths(0.15, pixel, arc, circle, 0.0, 2.0, 1000.0);
  EXPECT_GT(c.tangent_weight, 0.999999);
  EXPECT_NEAR(c.width_tan, 0.15, 1e-6);
}

}  // namespace
}  // namespace forsense3d
