#include "forsense3d/measure/normals.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forsense3d {
namespace {

const Intrinsics kK{320, 240, 250.0, 250.0, 159.5, 119.5};

// A plane n . p = d rendered into a depth image.
DepthImage PlaneDepth(const Eigen::Vector3d& n, double d) {
  DepthImage img(kK.width_px, kK.height_px);
  for (int v = 0; v < kK.height_px; ++v)
    for (int u = 0; u < kK.width_px; ++u) {
      const Eigen::Vector3d ray = PixelRay(kK, u, v);
      const double t = d / n.dot(ray);
      if (t > 0) img.at(u, v) = static_cast<float>(t);
    }
  return img;
}

TEST(ComputeNormals, RecoverATiltedPlaneAndFaceTheCamera) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, -1.0).normalized();
  const OrganisedCloud cloud = LiftToCloud(PlaneDepth(n, -2.0), kK);
  for (const auto& normals : {ComputeNormals(cloud), ComputeNormalsPcl(cloud)}) {
    int checked = 0;
    for (int v = 20; v < 220; v += 10)
      for (int u = 20; u < 300; u += 10) {
        ASSERT_TRUE(normals.valid(u, v)) << u << "," << v;
        const Eigen::Vector3d got = normals.at(u, v).cast<double>();
        EXPECT_GT(got.dot(n), 0.9999) << u << "," << v;  // facing the camera: n . p < 0
        EXPECT_LT(got.dot(cloud.at(u, v).cast<double>()), 0.0);
        ++checked;
      }
    EXPECT_GT(checked, 500);
  }
}

TEST(ComputeNormals, NoNormalAcrossADepthEdgeOrAtHoles) {
  DepthImage d(kK.width_px, kK.height_px, 2.0f);
  for (int v = 0; v < kK.height_px; ++v)
    for (int u = 160; u < kK.width_px; ++u) d.at(u, v) = 5.0f;
  const NormalImage n = ComputeNormals(LiftToCloud(d, kK));
  EXPECT_FALSE(n.valid(160, 100));
  EXPECT_FALSE(n.valid(159, 100));
  EXPECT_TRUE(n.valid(100, 100));
  EXPECT_TRUE(n.valid(250, 100));
  EXPECT_FALSE(n.valid(0, 0));  // border: no room for the tangents
}

TEST(AutoNormalStep, ScalesWithTheImage) {
  EXPECT_EQ(AutoNormalStep(848, 480), 3);
  EXPECT_EQ(AutoNormalStep(256, 192), 1);
  EXPECT_EQ(AutoNormalStep(1920, 1440), 9);
}

TEST(NormalParams, CheckRejectsBadValues) {
  NormalParams p;
  p.step_px = -1;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = {};
  p.max_relative_spread = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
