#include "forsense3d/measure/height_reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "forsense3d/measure/orientation.hpp"

namespace forsense3d {
namespace {

TEST(HeightReference, NamesRoundTrip) {
  for (HeightReference r : {HeightReference::kGround, HeightReference::kCamera})
    EXPECT_EQ(ParseHeightReference(ToString(r)), r);
  EXPECT_STREQ(ToString(HeightReference::kCamera), "camera");
  EXPECT_THROW(ParseHeightReference("sky"), std::invalid_argument);
}

TEST(OpticalAxisMeetsLine, AVerticalLineAheadMeetsItAtTheCamerasHeight) {
  // A vertical line (camera y down) 2 m ahead and 0.3 m to the right: the optical axis passes
  // nearest it at y = 0.
  const Eigen::Vector3d p = OpticalAxisMeetsLine({0.3, -0.8, 2.0}, {0.0, -1.0, 0.0});
  EXPECT_NEAR(p.x(), 0.3, 1e-12);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.z(), 2.0, 1e-12);
  // A line leaning towards the camera: the closest points of the two lines, by brute force.
  const Eigen::Vector3d c(0.1, 0.4, 3.0), a = Eigen::Vector3d(0.1, -1.0, -0.3).normalized();
  const Eigen::Vector3d q = OpticalAxisMeetsLine(c, a);
  double best = 1e9, best_t = 0.0;
  for (double t = -3.0; t <= 3.0; t += 1e-4) {
    const Eigen::Vector3d x = c + t * a;
    const double d = std::hypot(x.x(), x.y());  // distance from the optical axis
    if (d < best) best = d, best_t = t;
  }
  EXPECT_NEAR((q - (c + best_t * a)).norm(), 0.0, 1e-3);
  // Parallel to the optical axis: the point itself.
  EXPECT_TRUE(OpticalAxisMeetsLine(c, {0.0, 0.0, 1.0}).isApprox(c));
}

TEST(CameraReferencePlane, PutsTheSectionAtTheHeightAlongTheAxis) {
  const Eigen::Vector3d up(0.0, -1.0, 0.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -1.0, 0.0).normalized();  // 11 deg lean
  const Eigen::Vector3d p(0.1, 0.05, 2.0);
  const Plane plane = CameraReferencePlane(p, axis, up, 1.4);
  EXPECT_NEAR(HeightAlongAxis(plane, axis, p), 1.4, 1e-12);
  EXPECT_NEAR(HeightAlongAxis(plane, axis, p + 0.5 * axis), 1.9, 1e-12);
  EXPECT_TRUE(plane.normal_up.isApprox(up));
  EXPECT_THROW(CameraReferencePlane(p, -axis, up, 1.4), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
