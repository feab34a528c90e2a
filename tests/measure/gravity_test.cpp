#include "forsense3d/measure/gravity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace forsense3d {
namespace {

const Intrinsics kK{320, 240, 250.0, 250.0, 159.5, 119.5};

// A level camera 1.5 m above flat ground (y down): ground below the horizon, sky above.
OrganisedCloud GroundOnly(const Eigen::Vector3d& down) {
  DepthImage d(kK.width_px, kK.height_px);
  for (int v = 0; v < kK.height_px; ++v)
    for (int u = 0; u < kK.width_px; ++u) {
      const double s = down.dot(PixelRay(kK, u, v));
      if (s > 1e-3) d.at(u, v) = static_cast<float>(std::min(1.5 / s, 30.0));
    }
  return LiftToCloud(d, kK);
}

TEST(ResolveGravity, PrefersTheCapturesGravity) {
  const OrganisedCloud c = GroundOnly(Eigen::Vector3d::UnitY());
  const GravityEstimate g = ResolveGravity(Eigen::Vector3d(0, 2, 0.1), c);
  EXPECT_EQ(g.origin, GravityOrigin::kGiven);
  EXPECT_NEAR(g.down_in_camera.norm(), 1.0, 1e-12);
}

TEST(ResolveGravity, EstimatesFromTheDominantPlane) {
  const Eigen::Vector3d down = Eigen::Vector3d(0.15, 1.0, -0.2).normalized();
  const GravityEstimate g = ResolveGravity(std::nullopt, GroundOnly(down));
  EXPECT_EQ(g.origin, GravityOrigin::kDominantPlane);
  EXPECT_GT(g.down_in_camera.dot(down), 0.9999);
}

TEST(ResolveGravity, FallsBackToTheImageAxis) {
  const GravityEstimate g = ResolveGravity(std::nullopt, LiftToCloud(DepthImage(320, 240), kK));
  EXPECT_EQ(g.origin, GravityOrigin::kImageAxis);
  EXPECT_TRUE(g.down_in_camera.isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_STREQ(ToString(g.origin), "image_axis");
}

TEST(CameraTiltDeg, PitchRollAndPortrait) {
  const double d = M_PI / 180.0;
  EXPECT_NEAR(CameraTiltDeg({0, 1, 0}), 0.0, 1e-9);
  EXPECT_NEAR(CameraTiltDeg({1, 0, 0}), 0.0, 1e-9);                                 // portrait
  EXPECT_NEAR(CameraTiltDeg({0, std::cos(20 * d), std::sin(20 * d)}), 20.0, 1e-9);  // pitch
  EXPECT_NEAR(CameraTiltDeg({std::sin(10 * d), std::cos(10 * d), 0}), 10.0, 1e-9);  // roll
  EXPECT_NEAR(CameraTiltDeg({-std::cos(15 * d), 0, -std::sin(15 * d)}), 15.0, 1e-9);
}

TEST(GravityOrigin, NamesRoundTrip) {
  for (GravityOrigin o : {GravityOrigin::kGiven,
                          GravityOrigin::kDominantPlane,
                          GravityOrigin::kImageAxis,
                          GravityOrigin::kNone})
    EXPECT_EQ(ParseGravityOrigin(ToString(o)), o);
  EXPECT_THROW(ParseGravityOrigin("up"), std::invalid_argument);
  EXPECT_TRUE(std::isnan(CameraTiltDeg(Eigen::Vector3d::Zero())));
}

}  // namespace
}  // namespace forsense3d
