#include "forsense3d/core/plane.hpp"

#include <gtest/gtest.h>

namespace forsense3d {
namespace {

TEST(Plane, HeightIsSignedDistanceAlongTheUpNormal) {
  // Ground 1.5 m below a level camera (camera y points down).
  Plane p;
  p.normal_up = Eigen::Vector3d(0, -1, 0);
  p.offset_m = 1.5;
  EXPECT_DOUBLE_EQ(p.Height(Eigen::Vector3d(0.3, 1.5, 4.0)), 0.0);
  EXPECT_DOUBLE_EQ(p.Height(Eigen::Vector3d(0.0, 0.1, 2.0)), 1.4);
  EXPECT_DOUBLE_EQ(p.Height(Eigen::Vector3d(0.0, 2.0, 2.0)), -0.5);
}

}  // namespace
}  // namespace forsense3d
