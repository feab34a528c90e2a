#include "forsense3d/measure/normals.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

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

// Each node's normal as Eqs. (2)-(3) say, from box means summed directly over the node's
// window (in doubles): ComputeNormals' running sums over the lattice are the same sums in
// another order, so the normals agree to rounding. Every image size leaves another remainder
// of lattice rows and columns, and the radii reach past the image's edges.
TEST(ComputeNormals, EachNodesNormalIsEqs2And3OfItsWindowsBoxMeans) {
  Random rng(47);
  for (const auto& [w, h] : {std::pair{64, 48}, {65, 49}, {101, 31}, {37, 70}}) {
    const Intrinsics k{w, h, 0.8 * w, 0.8 * w, 0.5 * (w - 1), 0.5 * (h - 1)};
    // A curved, tilted surface with holes.
    DepthImage d(w, h);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const double x = (u - 0.5 * w) / w, y = (v - 0.5 * h) / h;
        d.at(u, v) = static_cast<float>(1.5 + 0.3 * x + 0.2 * y + 0.4 * x * x - 0.3 * x * y);
        if (rng.Uniform() < 0.06) d.at(u, v) = std::numeric_limits<float>::quiet_NaN();
      }
    const OrganisedCloud cloud = LiftToCloud(d, k);
    for (const int step : {1, 2, 3}) {
      for (const int radius : {step, 2 * step + 1}) {
        SCOPED_TRACE(::testing::Message()
                     << w << "x" << h << " step " << step << " radius " << radius);
        NormalParams p;
        p.step_px = step;
        p.smooth_radius_px = radius;
        const NormalImage normals = ComputeNormals(cloud, p);
        const int s = NormalGridStride(step);
        const int rn = (radius + s - 1) / s, gw = (w + s - 1) / s, gh = (h + s - 1) / s;
        const double min_count = std::max(3, (2 * rn + 1) * (2 * rn + 1) / 2);
        const double spread = p.max_relative_spread;
        // The box mean at node (gu, gv), NaN where too empty or spread.
        auto mean = [&](int gu, int gv) {
          Eigen::Vector3d sum = Eigen::Vector3d::Zero();
          double zz = 0.0, n = 0.0;
          for (int dv = -rn; dv <= rn; ++dv)
            for (int du = -rn; du <= rn; ++du) {
              const int u = (gu + du) * s, v = (gv + dv) * s;
              if (gu + du < 0 || gu + du >= gw || gv + dv < 0 || gv + dv >= gh) continue;
              const Eigen::Vector3f& q = cloud.at(u, v);
              if (!(q.z() == q.z())) continue;
              sum += q.cast<double>();
              zz += double(q.z()) * q.z();
              ++n;
            }
          Eigen::Vector3d m = sum / n;
          const double var = zz / n - m.z() * m.z();
          if (n < min_count || !(var <= spread * spread * m.z() * m.z()))
            return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()).eval();
          return m;
        };
        int compared = 0, agreeing = 0, differing_validity = 0;
        for (int gv = 1; gv + 1 < gh; ++gv)
          for (int gu = 1; gu + 1 < gw; ++gu) {
            const Eigen::Vector3d pl = mean(gu - 1, gv), pr = mean(gu + 1, gv),
                                  pu = mean(gu, gv - 1), pd = mean(gu, gv + 1), pc = mean(gu, gv);
            Eigen::Vector3d n = (pr - pl).cross(pd - pu);
            n.normalize();
            if (n.dot(pc) > 0.0) n = -n;
            const int u = gu * s, v = gv * s;
            const float z = d.at(u, v);
            // The node's own pixel takes its normal where its depth agrees with the mean.
            const bool expect_valid = n.allFinite() && z == z && std::abs(z - pc.z()) <= spread * z;
            if (expect_valid != normals.valid(u, v)) {
              ++differing_validity;
              continue;
            }
            if (!expect_valid) continue;
            ++compared;
            agreeing += normals.at(u, v).cast<double>().dot(n) > 1.0 - 1e-6;
          }
        EXPECT_GT(compared, (gw - 2) * (gh - 2) / 3);
        EXPECT_EQ(agreeing, compared);
        // Only a window exactly at the spread or agreement limit may round the other way.
        EXPECT_LE(differing_validity, 1);
      }
    }
  }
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
