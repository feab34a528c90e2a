#include "forsense3d/measure/circle_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forsense3d/core/random.hpp"

namespace forsense3d {
namespace {

std::vector<Eigen::Vector2d> Arc(const Eigen::Vector2d& c,
                                 double r,
                                 double from_deg,
                                 double to_deg,
                                 int n,
                                 double noise,
                                 Random& rng) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double a = (from_deg + (to_deg - from_deg) * i / (n - 1)) * M_PI / 180.0;
    const double rr = r + rng.Normal(0.0, noise);
    pts.emplace_back(c.x() + rr * std::cos(a), c.y() + rr * std::sin(a));
  }
  return pts;
}

TEST(FitCircle, ExactArcGivesTheCircle) {
  Random rng(1);
  const auto pts = Arc({0.1, 2.0}, 0.15, 190, 350, 80, 0.0, rng);
  const CircleFitResult r = FitCircle(pts, {0.0, 1.9}, 0.1);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.diameter_m, 0.30, 1e-6);
  EXPECT_NEAR(r.centre.x(), 0.1, 1e-6);
  EXPECT_NEAR(r.centre.y(), 2.0, 1e-6);
  EXPECT_NEAR(r.rms_m, 0.0, 1e-6);
  EXPECT_NEAR(r.arc_coverage_deg, 160.0, 0.1);
}

TEST(FitCircle, ShrugsOffOutliersAndReportsItsUncertainty) {
  Random rng(2);
  auto pts = Arc({0.0, 1.5}, 0.2, 200, 340, 200, 0.004, rng);
  for (int i = 0; i < 15; ++i) pts.emplace_back(rng.Uniform(-0.2, 0.2), rng.Uniform(1.6, 2.5));
  const CircleFitResult r = FitCircle(pts, {0.0, 1.45}, 0.15);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.diameter_m, 0.40, 0.01);
  EXPECT_NEAR(r.robust_sigma_m, 0.004, 0.0015);
  EXPECT_GT(r.diameter_sigma_m, 0.0);
  EXPECT_LT(r.diameter_sigma_m, 0.01);
}

TEST(FitCircle, ARadiusThatCollapsesIsNoFit) {
  // A whole circle of 0.1 mm diameter (points on one spot), from a 1 mm start: the radius,
  // free during the solve, ends below 0.1 mm and the fit is refused (a bound would have held
  // it at 0.1 mm and called that a fit); a 2 mm circle is still a fit.
  Random rng(3);
  const CircleFitResult tiny =
      FitCircle(Arc({0.0, 1.0}, 0.00005, 0, 360, 40, 0.0, rng), {0.0, 1.0}, 0.0005);
  EXPECT_FALSE(tiny.converged);
  const CircleFitResult small =
      FitCircle(Arc({0.0, 1.0}, 0.001, 0, 360, 40, 0.0, rng), {0.0, 1.0}, 0.001);
  ASSERT_TRUE(small.converged);
  EXPECT_NEAR(small.diameter_m, 0.002, 1e-6);
}

TEST(FitCircle, WritesNothingWhereTheSolverCannotFactorAStep) {
  // 80 points along a 4.6 m line with 1 cm of noise, from a start 2.6 m away (as a section
  // band across something that is no stem can give it): the radius runs away, and Ceres fails
  // to factor some of the steps on the way, which it reports through glog on stderr.
  Random rng(3);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 80; ++i) {
    const double t = i / 79.0;
    pts.emplace_back(-0.07 + 1.56 * t + rng.Normal(0.0, 0.01),
                     6.63 + 4.34 * t + rng.Normal(0.0, 0.01));
  }
  testing::internal::CaptureStderr();
  const CircleFitResult r = FitCircle(pts, {0.0, 8.69}, 0.052);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(r.num_points, 80);
}

TEST(ArcCoverageDeg, SpansTheLargestGapComplement) {
  std::vector<Eigen::Vector2d> pts = {{1, 0}, {0, 1}, {-1, 0}};
  EXPECT_NEAR(ArcCoverageDeg(pts, {0, 0}), 180.0, 1e-9);
  pts.push_back({0, -1});
  EXPECT_NEAR(ArcCoverageDeg(pts, {0, 0}), 270.0, 1e-9);
  EXPECT_EQ(ArcCoverageDeg({{1, 0}}, {0, 0}), 0.0);
}

}  // namespace
}  // namespace forsense3d
