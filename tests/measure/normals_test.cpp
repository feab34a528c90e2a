#include "forsense3d/measure/normals.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "forsense3d/core/random.hpp"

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

TEST(ComputeNormals, PixelsShareTheirGridNodesNormals) {
  // A tilted plane with a nearer block on it: 848 x 480 pixels share a grid's normals (every
  // third pixel a node), and pixels without a normal all point to the one NaN normal.
  const Intrinsics k{848, 480, 425.0, 425.0, 423.5, 239.5};
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.6, -1.0).normalized();
  DepthImage d(k.width_px, k.height_px);
  for (int v = 0; v < k.height_px; ++v)
    for (int u = 0; u < k.width_px; ++u) {
      const double t = -2.0 / n.dot(PixelRay(k, u, v));
      if (t > 0) d.at(u, v) = static_cast<float>(u > 300 && u < 400 ? 0.6 * t : t);
    }
  const NormalImage normals = ComputeNormals(LiftToCloud(d, k));
  ASSERT_EQ(normals.size(), static_cast<size_t>(k.width_px) * k.height_px);
  EXPECT_LE(normals.shared_normals_in_camera.size(), normals.size() / 9 + 1000);
  int nan_entries = 0;
  for (const Eigen::Vector3f& s : normals.shared_normals_in_camera)
    nan_entries += !(s.x() == s.x());
  EXPECT_GT(nan_entries, 0);
  int valid = 0, invalid = 0;
  for (size_t i = 0; i < normals.size(); ++i) {
    const int32_t j = normals.normal_of_pixel[i];
    ASSERT_GE(j, 0);
    ASSERT_LT(static_cast<size_t>(j), normals.shared_normals_in_camera.size());
    if (normals.valid(i)) {
      ++valid;
      EXPECT_NEAR(normals.at(i).norm(), 1.0f, 1e-5f);
    } else {
      ++invalid;  // the block's edges and the image border
    }
  }
  EXPECT_GT(valid, static_cast<int>(normals.size()) * 8 / 10);
  EXPECT_GT(invalid, 0);
  // Neither side of the block's edges has a normal; both faces have the plane's.
  EXPECT_FALSE(normals.valid(301, 240));
  EXPECT_GT(normals.at(250, 240).cast<double>().dot(n), 0.999);
  EXPECT_GT(normals.at(350, 240).cast<double>().dot(n), 0.999);
}

// The pixels' depths read from the image the cloud was lifted from give the same normals, to
// the index, as read from the cloud: on a noisy tilted plane with a step and holes of every
// kind (0, negative, NaN), at two normal steps.
TEST(ComputeNormals, TheLiftedImagesDepthsGiveTheSameNormalsAsTheClouds) {
  DepthImage d = PlaneDepth(Eigen::Vector3d(0.2, -0.5, 1.0).normalized(), 2.0);
  Random rng(21);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u) {
      float& z = d.at(u, v);
      const double kind = rng.Uniform();
      if (u > 200) z += 0.4f;  // a depth edge
      z += static_cast<float>(rng.Uniform(-0.004, 0.004));
      if (kind < 0.03)
        z = 0.0f;
      else if (kind < 0.05)
        z = -1.0f;
      else if (kind < 0.07)
        z = std::numeric_limits<float>::quiet_NaN();
    }
  const OrganisedCloud cloud = LiftToCloud(d, kK);
  for (const int step : {0, 2}) {
    NormalParams p;
    p.step_px = step;
    const NormalImage from_cloud = ComputeNormals(cloud, p);
    const NormalImage from_depth = ComputeNormals(cloud, d, p);
    EXPECT_EQ(from_depth.normal_of_pixel, from_cloud.normal_of_pixel) << step;
    ASSERT_EQ(from_depth.shared_normals_in_camera.size(),
              from_cloud.shared_normals_in_camera.size());
    int with_normal = 0;
    for (size_t i = 0; i < from_cloud.size(); ++i) with_normal += from_cloud.valid(i);
    EXPECT_GT(with_normal, static_cast<int>(from_cloud.size()) / 2) << step;
  }
  DepthImage other(kK.width_px + 1, kK.height_px);
  EXPECT_THROW(ComputeNormals(cloud, other), std::invalid_argument);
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
