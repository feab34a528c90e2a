#include "forsense3d/core/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace forsense3d {
namespace {

const Intrinsics kD455{848, 480, 425.0, 425.0, 424.0, 240.0};

TEST(Deproject, RoundTripsPixelToPointToPixel) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 847.0), v(0.0, 479.0), z(0.2, 12.0);
  for (int i = 0; i < 1000; ++i) {
    const double uu = u(rng), vv = v(rng), zz = z(rng);
    const Eigen::Vector3d p = Deproject(kD455, uu, vv, zz);
    EXPECT_DOUBLE_EQ(p.z(), zz);
    const Eigen::Vector2d px = Project(kD455, p);
    EXPECT_NEAR(px.x(), uu, 1e-9);
    EXPECT_NEAR(px.y(), vv, 1e-9);
  }
}

TEST(Deproject, PrincipalPointLiesOnTheOpticalAxis) {
  const Eigen::Vector3d p = Deproject(kD455, kD455.cx_px, kD455.cy_px, 3.0);
  EXPECT_DOUBLE_EQ(p.x(), 0.0);
  EXPECT_DOUBLE_EQ(p.y(), 0.0);
  // x right, y down: a pixel to the right and below the centre has positive x and y.
  const Eigen::Vector3d q = Deproject(kD455, 524.0, 340.0, 4.25);
  EXPECT_DOUBLE_EQ(q.x(), 1.0);
  EXPECT_DOUBLE_EQ(q.y(), 1.0);
}

TEST(PixelRay, ParameterIsZDepth) {
  const Eigen::Vector3d d = PixelRay(kD455, 100.0, 50.0);
  EXPECT_DOUBLE_EQ(d.z(), 1.0);
  const Eigen::Vector3d p = 2.5 * d;
  EXPECT_TRUE(p.isApprox(Deproject(kD455, 100.0, 50.0, 2.5)));
}

TEST(Intrinsics, CheckRejectsBadValues) {
  EXPECT_NO_THROW(kD455.Check());
  Intrinsics k = kD455;
  k.fx_px = 0.0;
  EXPECT_THROW(k.Check(), std::invalid_argument);
  k = kD455;
  k.fy_px = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(k.Check(), std::invalid_argument);
  k = kD455;
  k.cx_px = std::numeric_limits<double>::infinity();
  EXPECT_THROW(k.Check(), std::invalid_argument);
  k = kD455;
  k.width_px = 0;
  EXPECT_THROW(k.Check(), std::invalid_argument);
}

TEST(Intrinsics, ScaledKeepsRaysThroughCorrespondingPixels) {
  const Intrinsics k2 = kD455.Scaled(2.0);
  EXPECT_EQ(k2.width_px, 1696);
  EXPECT_EQ(k2.height_px, 960);
  // The left edge of pixel 0 (u = -0.5) is the left edge of pixel 0 at the new scale too.
  EXPECT_NEAR(PixelRay(kD455, -0.5, -0.5).x(), PixelRay(k2, -0.5, -0.5).x(), 1e-12);
  EXPECT_NEAR(PixelRay(kD455, 10.0, 20.0).y(), PixelRay(k2, 20.5, 40.5).y(), 1e-12);
}

TEST(DepthImage, CountsValidPixels) {
  DepthImage d(4, 3);
  EXPECT_EQ(d.NumValid(), 0);
  d.at(1, 2) = 1.5f;
  d.at(3, 0) = 0.2f;
  EXPECT_EQ(d.NumValid(), 2);
  EXPECT_TRUE(d.valid(1, 2));
  EXPECT_FALSE(d.valid(0, 0));
}

TEST(MapPixel, FollowsTheSharedRay) {
  // An rgb stream at 4x the depth stream's resolution, same viewpoint.
  const Intrinsics depth{256, 192, 200.0, 200.0, 127.5, 95.5};
  const Intrinsics rgb{1024, 768, 800.0, 800.0, 511.5, 383.5};
  const Eigen::Vector2d in_rgb = MapPixel(depth, rgb, 10.0, 20.0);
  EXPECT_TRUE(PixelRay(depth, 10.0, 20.0).isApprox(PixelRay(rgb, in_rgb.x(), in_rgb.y())));
  const Eigen::Vector2d back = MapPixel(rgb, depth, in_rgb.x(), in_rgb.y());
  EXPECT_NEAR(back.x(), 10.0, 1e-12);
  EXPECT_NEAR(back.y(), 20.0, 1e-12);
}

}  // namespace
}  // namespace forsense3d
