#include "forsense3d/core/azimuth.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace forsense3d {
namespace {

TEST(AzimuthSeenFromCamera, TowardsRightAwayLeftForAnyPitch) {
  // Camera frame: x right, y down, z forward. Towards the camera is -z, its right +x.
  for (double pitch_deg : {0.0, 20.0, -35.0}) {
    const Eigen::Matrix3d pitch =
        Eigen::AngleAxisd(pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Vector3d down = pitch * Eigen::Vector3d(0, 1, 0);
    auto az = [&](const Eigen::Vector3d& v) { return AzimuthSeenFromCamera(pitch * v, down); };
    EXPECT_NEAR(az(Eigen::Vector3d(0, 0, -1)), 0.0, 1e-9) << pitch_deg;
    EXPECT_NEAR(az(Eigen::Vector3d(1, 0, 0)), 90.0, 1e-9) << pitch_deg;
    EXPECT_NEAR(az(Eigen::Vector3d(0, -0.3, 1)), 180.0, 1e-9) << pitch_deg;  // up and away
    EXPECT_NEAR(az(Eigen::Vector3d(-1, 0.2, 0)), 270.0, 1e-9) << pitch_deg;
  }
  EXPECT_TRUE(
      std::isnan(AzimuthSeenFromCamera(Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 1, 0))));
}

}  // namespace
}  // namespace forsense3d
