#include "forsense3d/measure/section_outline.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "forsense3d/core/random.hpp"

namespace forsense3d {
namespace {

/// An elliptical section (semi-axes a, b, major axis at `theta`) about (cx, cy) in the plane z
/// = 1.4.
struct Ellipse {
  double a, b, theta, cx = 0.0, cy = 0.0;
  Eigen::Vector2d At(double t) const {
    const Eigen::Vector2d local(a * std::cos(t), b * std::sin(t));
    return Eigen::Vector2d(cx, cy) + Eigen::Rotation2Dd(theta) * local;
  }
  Eigen::Vector2d Normal(double t) const {
    const Eigen::Vector2d local(b * std::cos(t), a * std::sin(t));
    return (Eigen::Rotation2Dd(theta) * local).normalized();
  }
  double Perimeter() const {  // Ramanujan's second approximation
    const double h = std::pow((a - b) / (a + b), 2);
    return M_PI * (a + b) * (1.0 + 3.0 * h / (10.0 + std::sqrt(4.0 - 3.0 * h)));
  }
  /// Extent across the direction of sight `s` (unit).
  double WidthAcross(const Eigen::Vector2d& s) const {
    const Eigen::Vector2d n(-s.y(), s.x());
    double lo = 1e9, hi = -1e9;
    for (int i = 0; i < 3600; ++i) {
      const double t = At(2.0 * M_PI * i / 3600).dot(n);
      lo = std::min(lo, t), hi = std::max(hi, t);
    }
    return hi - lo;
  }
};

/// Views from cameras at `cams`: the visible half of the outline (points whose normal faces
/// the camera), with radial noise, and the width across the line of sight as the diameter.
std::vector<OutlineView> ViewsOf(const Ellipse& e,
                                 const std::vector<Eigen::Vector2d>& cams,
                                 double noise_m,
                                 Random& rng) {
  std::vector<OutlineView> views;
  for (const Eigen::Vector2d& c : cams) {
    OutlineView v;
    v.camera_in_world_m = Eigen::Vector3d(c.x(), c.y(), 1.4);
    for (int i = 0; i < 400; ++i) {
      const double t = 2.0 * M_PI * i / 400;
      const Eigen::Vector2d p = e.At(t);
      if ((p - c).dot(e.Normal(t)) >= 0.0) continue;  // faces away
      const Eigen::Vector2d sight = (p - c).normalized();
      const Eigen::Vector2d q = p + rng.Normal(0.0, noise_m) * sight;
      v.points_in_world_m.push_back(Eigen::Vector3f(q.x(), q.y(), 1.4));
    }
    v.diameter_m = e.WidthAcross((Eigen::Vector2d(e.cx, e.cy) - c).normalized());
    views.push_back(v);
  }
  return views;
}

std::vector<Eigen::Vector2d> WalkPast(double distance_m, double half_span_m, int n) {
  std::vector<Eigen::Vector2d> cams;
  for (int i = 0; i < n; ++i)
    cams.emplace_back(-half_span_m + 2.0 * half_span_m * i / (n - 1), -distance_m);
  return cams;
}

TEST(SectionOutline, CircleFromOneSideGivesItsDiameter) {
  Random rng(1);
  const Ellipse e{0.15, 0.15, 0.0};
  const SectionOutline o =
      FuseSectionOutline(ViewsOf(e, WalkPast(3.0, 1.5, 20), 0.0, rng), Eigen::Vector3d::UnitZ());
  ASSERT_EQ(o.status, MeasureStatus::kOk);
  EXPECT_NEAR(o.tape_diameter_m, 0.30, 0.001);
  EXPECT_NEAR(o.fitted_diameter_m, 0.30, 0.001);
  EXPECT_LT(o.ovality, 0.005);
  EXPECT_NEAR(o.azimuth_range_deg, 2.0 * std::atan(1.5 / 3.0) * 180.0 / M_PI, 0.5);
  EXPECT_NEAR(o.centre_in_world_m.x(), 0.0, 1e-3);
  EXPECT_NEAR(o.centre_in_world_m.z(), 1.4, 1e-6);
}

TEST(SectionOutline, OvalSeenFromOneSideReadsItsTapeNotItsWidth) {
  Random rng(2);
  for (double theta_deg : {0.0, 45.0, 90.0, 135.0}) {
    const Ellipse e{0.1575, 0.1425, theta_deg * M_PI / 180.0, 2.0, 0.5};  // 10% ovality
    const std::vector<Eigen::Vector2d> cams = WalkPast(3.0, 1.5, 24);
    std::vector<Eigen::Vector2d> shifted;
    for (const Eigen::Vector2d& c : cams) shifted.push_back(c + Eigen::Vector2d(2.0, 0.5));
    const std::vector<OutlineView> views = ViewsOf(e, shifted, 0.0, rng);
    SectionOutlineParams sp;

    const SectionOutline o = FuseSectionOutline(views, Eigen::Vector3d::UnitZ(), sp);
    ASSERT_EQ(o.status, MeasureStatus::kOk);
    const double tape = e.Perimeter() / M_PI;
    std::vector<double> widths;
    for (const OutlineView& v : views) widths.push_back(v.diameter_m);
    std::sort(widths.begin(), widths.end());
    const double median = widths[widths.size() / 2];
    SCOPED_TRACE(theta_deg);
    EXPECT_NEAR(o.tape_diameter_m, tape, 0.002);
    EXPECT_NEAR(o.ovality, 0.1, 0.02);
    if (theta_deg == 0.0 || theta_deg == 90.0) EXPECT_GT(std::abs(median - tape), 0.01);
  }
}

TEST(SectionOutline, NoisyViewsOfAnOvalBeatTheirMedianWidth) {
  // 1 cm depth noise per point (a D455 at 3 m), 3 mm per view's diameter, 10 seeds.
  double err_fused = 0.0, err_median = 0.0;
  for (int seed = 0; seed < 10; ++seed) {
    Random rng(100 + seed);
    const double theta = rng.Uniform(0.0, M_PI);
    const Ellipse e{0.1605, 0.1395, theta, 0.0, 0.0};  // 14% ovality
    std::vector<OutlineView> views = ViewsOf(e, WalkPast(3.0, 1.5, 40), 0.01, rng);
    std::vector<double> widths;
    for (OutlineView& v : views) {
      v.diameter_m += rng.Normal(0.0, 0.003);
      widths.push_back(v.diameter_m);
    }
    std::sort(widths.begin(), widths.end());
    const SectionOutline o = FuseSectionOutline(views, Eigen::Vector3d::UnitZ());
    ASSERT_EQ(o.status, MeasureStatus::kOk);
    const double tape = e.Perimeter() / M_PI;
    err_fused += std::abs(o.tape_diameter_m - tape) / 10;
    err_median += std::abs(widths[widths.size() / 2] - tape) / 10;
  }
  EXPECT_LT(err_fused, 0.005);
  EXPECT_LT(err_fused, 0.5 * err_median);
}

TEST(SectionOutline, ACameraHeldStillAddsNothingToItsWidth) {
  Random rng(3);
  const Ellipse e{0.16, 0.14, 0.3};
  const std::vector<Eigen::Vector2d> cams(8, Eigen::Vector2d(0.0, -2.5));
  const SectionOutline o = FuseSectionOutline(ViewsOf(e, cams, 0.0, rng), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(o.status, MeasureStatus::kTooFewPoints);
  EXPECT_NEAR(o.azimuth_range_deg, 0.0, 1e-9);
  EXPECT_TRUE(std::isnan(o.tape_diameter_m));
  const SectionOutline one = FuseSectionOutline(ViewsOf(e, {Eigen::Vector2d(0, -2.5)}, 0.0, rng),
                                                Eigen::Vector3d::UnitZ());
  EXPECT_EQ(one.status, MeasureStatus::kTooFewPoints);
  EXPECT_EQ(one.num_views, 1);
}

TEST(SectionOutline, AFewViewsGiveNoOutline) {
  // Five views spread over a walk (a tree hidden for most of it) are fewer than the ellipse's
  // five unknowns need; six give an outline.
  Random rng(5);
  const Ellipse e{0.16, 0.14, 0.3};
  const SectionOutline five =
      FuseSectionOutline(ViewsOf(e, WalkPast(3.0, 1.5, 5), 0.0, rng), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(five.status, MeasureStatus::kTooFewPoints);
  EXPECT_EQ(five.num_views, 5);
  const SectionOutline six =
      FuseSectionOutline(ViewsOf(e, WalkPast(3.0, 1.5, 6), 0.0, rng), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(six.status, MeasureStatus::kOk);
}

TEST(SectionOutline, TiltedAxisSectionsAreCutAcrossTheAxis) {
  // The same circle in a plane perpendicular to a leaning axis.
  Random rng(4);
  const Ellipse e{0.15, 0.15, 0.0};
  std::vector<OutlineView> views = ViewsOf(e, WalkPast(3.0, 1.5, 12), 0.0, rng);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.1, 0.05, 1.0).normalized();
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis);
  for (OutlineView& v : views) {
    for (Eigen::Vector3f& p : v.points_in_world_m) p = (q * p.cast<double>()).cast<float>();
    v.camera_in_world_m = q * v.camera_in_world_m;
  }
  const SectionOutline o = FuseSectionOutline(views, axis);
  ASSERT_EQ(o.status, MeasureStatus::kOk);
  EXPECT_NEAR(o.tape_diameter_m, 0.30, 0.001);
  EXPECT_NEAR((o.centre_in_world_m - q * Eigen::Vector3d(0, 0, 1.4)).norm(), 0.0, 0.002);
}

TEST(SectionOutline, AnImplausibleOutlineIsAFailedFit) {
  // A section 50% oval (no stem's): more than max_ovality, so a failed fit, not a reading.
  Random rng(5);
  const Ellipse e{0.2, 0.12, 0.0};
  std::vector<OutlineView> views = ViewsOf(e, WalkPast(3.0, 1.5, 12), 0.0, rng);
  const SectionOutline o = FuseSectionOutline(views, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(o.status, MeasureStatus::kFitDisagreement);
  EXPECT_TRUE(std::isnan(o.tape_diameter_m));
}

TEST(SectionOutline, ParamsAreChecked) {
  SectionOutlineParams p;
  p.min_views = 0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = {};
  p.width_se_m = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
