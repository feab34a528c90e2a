#include "forsense3d/synth/splat.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../measure/synthetic_frame.hpp"
#include "forsense3d/synth/generate.hpp"

namespace forsense3d::synth {
namespace {

std::vector<Eigen::Vector3d> CylinderCloud(double radius, double height, double spacing) {
  std::vector<Eigen::Vector3d> pts;
  const int around = static_cast<int>(std::round(2 * M_PI * radius / spacing));
  for (double z = 0.0; z <= height; z += spacing)
    for (int i = 0; i < around; ++i) {
      const double a = 2 * M_PI * (i + 0.5 * (static_cast<int>(z / spacing) % 2)) / around;
      pts.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
    }
  return pts;
}

TEST(MakeSplats, RadiiFollowTheSpacingAndNormalsThePlane) {
  std::vector<Eigen::Vector3d> grid;
  const double s = 0.01;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) grid.emplace_back(i * s, j * s, 0.3 * i * s);  // a tilted plane
  const SplatCloud c = MakeSplats(grid);
  const Eigen::Vector3d n = Eigen::Vector3d(-0.3, 0.0, 1.0).normalized();
  const size_t mid = 20 * 40 + 20;
  EXPECT_GT(std::abs(c.normals[mid].dot(n)), 0.999);
  // Interior points: r = 0.75 x 1.21 s (in-plane spacing along x is s sqrt(1.09)).
  EXPECT_NEAR(c.radii_m[mid], 0.75 * 0.0127, 0.0015);
  EXPECT_NEAR(c.median_spacing_m, 0.0127, 0.0015);
  EXPECT_THROW(MakeSplats({{0, 0, 0}, {1, 0, 0}}), std::invalid_argument);
}

TEST(RenderSplats, DenseCylinderCloudMatchesTheAnalyticRender) {
  // The analytic scene: an upright 30 cm cylinder 2 m in front of a level camera, flat ground.
  Scene scene = testing::UprightStem(0.30, 2.0, false);
  const CaptureSynthesizer synth(scene);
  const SyntheticFrame exact = synth.RenderFrame(0);
  const SplatCloud splats = MakeSplats(CylinderCloud(0.15, 3.0, 0.005));
  const RenderedFrame r = RenderSplats(splats, synth.Pose(0), synth.intrinsics(), 30.0, 0.0);
  const int w = synth.intrinsics().width_px, h = synth.intrinsics().height_px;
  int compared = 0, covered = 0, stem_pixels = 0;
  double worst = 0.0;
  for (int v = 1; v < h - 1; ++v)
    for (int u = 1; u < w - 1; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      auto stem = [&](int du, int dv) {
        return exact.exact.kind[static_cast<size_t>(v + dv) * w + u + du] ==
               static_cast<uint8_t>(HitKind::kStem);
      };
      // Stem pixels away from the silhouette (and below the cloud's top at 3 m).
      if (!(stem(0, 0) && stem(-1, 0) && stem(1, 0) && stem(0, -1) && stem(0, 1))) continue;
      const Eigen::Vector3d p = synth.Pose(0).position_m + synth.Pose(0).world_from_camera *
                                                               (PixelRay(synth.intrinsics(), u, v) *
                                                                exact.exact.depth.at(u, v));
      if (p.z() > 2.95) continue;
      ++stem_pixels;
      if (r.kind[i] != static_cast<uint8_t>(HitKind::kStem)) continue;
      ++covered;
      ++compared;
      worst = std::max(
          worst, std::abs(static_cast<double>(r.depth.depth_m[i]) - exact.exact.depth.depth_m[i]));
    }
  ASSERT_GT(stem_pixels, 10000);
  EXPECT_GT(covered, 0.999 * stem_pixels);  // no holes show through
  EXPECT_LT(worst, 0.002) << compared;
  // The added ground plane is where the analytic ground is.
  const size_t below = static_cast<size_t>(h - 5) * w + 20;
  ASSERT_EQ(r.kind[below], static_cast<uint8_t>(HitKind::kGround));
  EXPECT_NEAR(r.depth.depth_m[below], exact.exact.depth.depth_m[below], 1e-4);
}

}  // namespace
}  // namespace forsense3d::synth
