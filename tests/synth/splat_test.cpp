#include "forsense3d/synth/splat.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

TEST(MakeSplats, ANoisyDenseScanIsNotTakenForStrays) {
  // 1 cm grid with 4 mm of noise: the offsets from the fitted surface are noise, not strays.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.004);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) pts.emplace_back(0.01 * i, 0.01 * j, noise(rng));
  pts.emplace_back(0.3, 0.3, 0.08);  // one stray 8 cm off the surface
  const SplatCloud c = MakeSplats(pts);
  int drawn = 0;
  for (size_t i = 0; i + 1 < pts.size(); ++i) drawn += c.radii_m[i] > 0.0;
  EXPECT_GT(drawn, 0.98 * 3600);  // a few fall at the borders, where neighbourhoods are one-sided
  EXPECT_EQ(c.radii_m.back(), 0.0);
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

// A sparse scan: 25 cm radius, points jittered about a 6 cm grid (about the spacing of a
// thinned TLS stem), 2 mm of noise.
std::vector<Eigen::Vector3d> SparseJitteredCylinder(double radius, double spacing, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3 * spacing, 0.3 * spacing);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<Eigen::Vector3d> pts;
  const int around = static_cast<int>(std::round(2 * M_PI * radius / spacing));
  for (double z = 0.0; z <= 3.0; z += spacing)
    for (int i = 0; i < around; ++i) {
      const double a = 2 * M_PI * i / around + jitter(rng) / radius;
      const double rr = radius + noise(rng);
      pts.emplace_back(rr * std::cos(a), rr * std::sin(a), z + jitter(rng));
    }
  return pts;
}

struct RowCoverage {
  double holes = 0.0;        ///< fraction of analytic stem pixels with no splat depth
  double width_error = 0.0;  ///< mean |rendered - analytic| silhouette width per row, pixels
  double width_bias = 0.0;   ///< mean rendered - analytic width, pixels
};

RowCoverage CompareRows(const RenderedFrame& r, const RenderedFrame& exact, int w, int h) {
  RowCoverage out;
  long stem = 0, missing = 0;
  int rows = 0;
  for (int v = h / 4; v < h / 2; ++v) {  // rows above the ground and below the cloud's top
    int e0 = w, e1 = -1, r0 = w, r1 = -1;
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      const bool es = exact.kind[i] == static_cast<uint8_t>(HitKind::kStem);
      const bool rs = r.kind[i] == static_cast<uint8_t>(HitKind::kStem);
      if (es) {
        e0 = std::min(e0, u), e1 = std::max(e1, u);
        ++stem;
        if (!rs) ++missing;
      }
      if (rs) r0 = std::min(r0, u), r1 = std::max(r1, u);
    }
    if (e1 < 0 || r1 < 0) continue;
    const double dw = static_cast<double>((r1 - r0) - (e1 - e0));
    out.width_error += std::abs(dw);
    out.width_bias += dw;
    ++rows;
  }
  out.holes = stem > 0 ? static_cast<double>(missing) / static_cast<double>(stem) : 1.0;
  if (rows > 0) out.width_error /= rows, out.width_bias /= rows;
  return out;
}

TEST(RenderSplats, CurvedPatchesKeepASparseStemsSilhouette) {
  // Flat discs big enough to close a sparse scan stick out at the silhouette (by up to
  // r^2 / (2 R) each side); patches bent to the fitted curvature follow the surface.
  Scene scene = testing::UprightStem(0.50, 1.5, false);
  const CaptureSynthesizer synth(scene);
  const SyntheticFrame exact = synth.RenderFrame(0);
  const std::vector<Eigen::Vector3d> pts = SparseJitteredCylinder(0.25, 0.06, 7);
  SplatParams flat;
  flat.curved = false;
  flat.max_radius_m = 0.10;
  SplatParams curved = flat;
  curved.curved = true;
  const int w = synth.intrinsics().width_px, h = synth.intrinsics().height_px;
  const RowCoverage f =
      CompareRows(RenderSplats(MakeSplats(pts, flat), synth.Pose(0), synth.intrinsics(), 30.0, NAN),
                  exact.exact,
                  w,
                  h);
  const RowCoverage c = CompareRows(
      RenderSplats(MakeSplats(pts, curved), synth.Pose(0), synth.intrinsics(), 30.0, NAN),
      exact.exact,
      w,
      h);
  EXPECT_LT(c.holes, 0.002);
  EXPECT_LT(f.holes, 0.002);
  EXPECT_LT(c.width_error, 0.6 * f.width_error)
      << "flat " << f.width_bias << " curved " << c.width_bias;
  EXPECT_LT(std::abs(c.width_bias), 2.0);
}

TEST(RenderSplats, AGapInTheScanDoesNotShowTheInsideOfTheFarSide) {
  // A 30 cm stem 2 m in front of the camera, its scan missing a 60-degree sector facing the
  // camera (TLS shadow). Flat two-sided discs show the inside of the far side through the
  // gap; patches that know their outside leave the gap empty (nothing behind the stem here).
  Scene scene = testing::UprightStem(0.30, 2.0, false);
  const CaptureSynthesizer synth(scene);
  const CameraPose pose = synth.Pose(0);
  const Eigen::Vector3d to_camera =
      Eigen::Vector3d(pose.position_m.x(), pose.position_m.y(), 0.0).normalized();
  std::vector<Eigen::Vector3d> pts;
  for (const Eigen::Vector3d& p : CylinderCloud(0.15, 3.0, 0.005)) {
    const Eigen::Vector3d radial = Eigen::Vector3d(p.x(), p.y(), 0.0).normalized();
    if (radial.dot(to_camera) < std::cos(30.0 * M_PI / 180.0)) pts.push_back(p);
  }
  SplatParams two_sided;
  two_sided.cull_back_faces = false;
  const RenderedFrame seen_inside =
      RenderSplats(MakeSplats(pts, two_sided), pose, synth.intrinsics(), 30.0, NAN);
  const SplatCloud splats = MakeSplats(pts);
  int known = 0;
  for (int8_t o : splats.outside) known += o != 0;
  EXPECT_GT(known, 0.95 * static_cast<double>(pts.size()));
  const RenderedFrame culled = RenderSplats(splats, pose, synth.intrinsics(), 30.0, NAN);
  // The gap's pixels: where the analytic front surface lies within 25 degrees of the middle.
  const SyntheticFrame exact = synth.RenderFrame(0);
  const int w = synth.intrinsics().width_px, h = synth.intrinsics().height_px;
  int gap = 0, inside_shown = 0, culled_shown = 0;
  for (int v = h / 4; v < h / 2; ++v)
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      if (exact.exact.kind[i] != static_cast<uint8_t>(HitKind::kStem)) continue;
      const Eigen::Vector3d p =
          pose.position_m + pose.world_from_camera *
                                (PixelRay(synth.intrinsics(), u, v) * exact.exact.depth.depth_m[i]);
      if (Eigen::Vector3d(p.x(), p.y(), 0.0).normalized().dot(to_camera) <
          std::cos(25.0 * M_PI / 180.0))
        continue;
      ++gap;
      inside_shown += seen_inside.kind[i] == static_cast<uint8_t>(HitKind::kStem);
      culled_shown += culled.kind[i] == static_cast<uint8_t>(HitKind::kStem);
    }
  ASSERT_GT(gap, 500);
  EXPECT_GT(inside_shown, 0.9 * gap);   // the far side's inside, 30 cm further away
  EXPECT_LT(culled_shown, 0.02 * gap);  // left empty
}

}  // namespace
}  // namespace forsense3d::synth
