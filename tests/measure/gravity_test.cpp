#include "forsense3d/measure/gravity.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace forsense3d
