#include "forsense3d/measure/ground_plane.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "forsense3d/core/random.hpp"

namespace forsense3d {
namespace {

// Points on a plane 1.4 m below a camera tilted by `tilt_deg`, with Gaussian noise and
// a fraction of outliers (a trunk standing on it).
std::vector<Eigen::Vector3f> GroundPoints(const Eigen::Vector3d& up,
                                          double height,
                                          double noise,
                                          double outlier_fraction,
                                          uint64_t seed) {
  Random rng(seed);
  const Eigen::Vector3d a = up.unitOrthogonal(), b = up.cross(a);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 5000; ++i) {
    Eigen::Vector3d p = -height * up + rng.Uniform(-3, 3) * a + rng.Uniform(1, 8) * b;
    if (rng.Uniform() < outlier_fraction) p += rng.Uniform(0.2, 2.0) * up;
    p += rng.Normal(0.0, noise) * up;
    pts.push_back(p.cast<float>());
  }
  return pts;
}

TEST(FitGroundPlane, RecoversANoisyPlaneWithOutliers) {
  const Eigen::Vector3d up = Eigen::Vector3d(0.1, -1.0, 0.2).normalized();
  const auto pts = GroundPoints(up, 1.4, 0.01, 0.3, 7);
  const GroundPlaneResult r = FitGroundPlane(pts, -up);
  ASSERT_EQ(r.status, MeasureStatus::kOk);
  EXPECT_LT(std::acos(std::min(1.0, r.plane.normal_up.dot(up))) * 180.0 / M_PI, 0.3);
  EXPECT_NEAR(r.plane.offset_m, 1.4, 0.005);  // the camera is 1.4 m above it
  EXPECT_NEAR(r.plane.Height(Eigen::Vector3d::Zero()), 1.4, 0.005);
  EXPECT_NEAR(r.rms_m, 0.01, 0.003);
  EXPECT_NEAR(r.tilt_deg, 0.0, 0.3);
  EXPECT_GT(r.num_inliers, 2500);
}

TEST(FitGroundPlane, RejectsAPlaneFarFromLevel) {
  const Eigen::Vector3d up = Eigen::Vector3d(0.0, -1.0, 0.0);
  const auto pts = GroundPoints(up, 1.4, 0.005, 0.0, 3);
  // Gravity given 60 degrees away from the plane's normal: a wall, not ground.
  const Eigen::Vector3d g(std::sin(M_PI / 3), std::cos(M_PI / 3), 0.0);
  const GroundPlaneResult r = FitGroundPlane(pts, g);
  EXPECT_EQ(r.status, MeasureStatus::kNoGround);
  EXPECT_NEAR(r.tilt_deg, 60.0, 0.5);
}

TEST(FitGroundPlane, TooFewPointsIsNoGround) {
  const std::vector<Eigen::Vector3f> pts(10, Eigen::Vector3f(0, 1, 2));
  EXPECT_EQ(FitGroundPlane(pts, Eigen::Vector3d::UnitY()).status, MeasureStatus::kNoGround);
}

TEST(FitScenePlanes, FindsTheLargestFirstEachFacingTheCamera) {
  const Eigen::Vector3d up = Eigen::Vector3d(0.0, -1.0, 0.1).normalized();
  std::vector<Eigen::Vector3f> pts = GroundPoints(up, 1.2, 0.005, 0.1, 4);
  // A wall 3 m ahead holding about half as many points.
  Random rng(11);
  const size_t n = pts.size() / 2;
  for (size_t i = 0; i < n; ++i)
    pts.emplace_back(static_cast<float>(rng.Uniform(-1.5, 1.5)),
                     static_cast<float>(rng.Uniform(-1.0, 1.0)),
                     static_cast<float>(3.0 + rng.Normal(0.0, 0.005)));
  const std::vector<ScenePlane> planes = FitScenePlanes(pts, 4, 0.05);
  ASSERT_EQ(planes.size(), 2u);
  EXPECT_GT(planes[0].plane.normal_up.dot(up), 0.999);
  EXPECT_NEAR(planes[0].plane.offset_m, 1.2, 0.01);
  EXPECT_GT(planes[1].plane.normal_up.dot(-Eigen::Vector3d::UnitZ()), 0.999);
  EXPECT_NEAR(planes[1].plane.offset_m, 3.0, 0.01);
  EXPECT_GT(planes[0].num_inliers, planes[1].num_inliers);
}

}  // namespace
}  // namespace forsense3d
