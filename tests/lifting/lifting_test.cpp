#include "forsense3d/lifting/lifting.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "forsense3d/core/random.hpp"

namespace forsense3d {
namespace {

const Intrinsics kDepthK{256, 192, 193.6, 193.6, 127.5, 95.5};

TEST(LiftToCloud, DeprojectsValidPixelsAndMarksHolesNan) {
  DepthImage d(kDepthK.width_px, kDepthK.height_px, 2.0f);
  d.at(10, 20) = 0.0f;
  const OrganisedCloud c = LiftToCloud(d, kDepthK);
  ASSERT_EQ(c.width_px, 256);
  EXPECT_FALSE(c.valid(10, 20));
  EXPECT_TRUE(std::isnan(c.at(10, 20).x()));
  ASSERT_TRUE(c.valid(200, 150));
  const Eigen::Vector3d expected = Deproject(kDepthK, 200, 150, 2.0);
  EXPECT_NEAR(c.at(200, 150).x(), expected.x(), 1e-6);
  EXPECT_NEAR(c.at(200, 150).y(), expected.y(), 1e-6);
  EXPECT_FLOAT_EQ(c.at(200, 150).z(), 2.0f);
}

TEST(LiftToCloud, EveryPixelAsTheModelSaysAndEveryHoleNanInAllThree) {
  // Random depths with holes of every kind (0, negative, NaN) among them, on an odd width.
  const Intrinsics k{37, 11, 30.5, 29.25, 17.75, 5.5};
  DepthImage d(k.width_px, k.height_px);
  Random rng(11);
  for (float& z : d.depth_m) {
    const double kind = rng.Uniform();
    z = kind < 0.1   ? 0.0f
        : kind < 0.2 ? -1.5f
        : kind < 0.3 ? std::numeric_limits<float>::quiet_NaN()
                     : static_cast<float>(rng.Uniform(0.2, 9.0));
  }
  const OrganisedCloud c = LiftToCloud(d, k);
  for (int v = 0; v < k.height_px; ++v)
    for (int u = 0; u < k.width_px; ++u) {
      const float z = d.at(u, v);
      const Eigen::Vector3f& p = c.at(u, v);
      if (!(z > 0.0f)) {
        EXPECT_TRUE(std::isnan(p.x()) && std::isnan(p.y()) && std::isnan(p.z())) << u << "," << v;
        continue;
      }
      // x = (u - cx) / fx * z and y = (v - cy) / fy * z, in double, then rounded to float.
      EXPECT_EQ(p.x(), static_cast<float>((u - k.cx_px) * (1.0 / k.fx_px) * z)) << u << "," << v;
      EXPECT_EQ(p.y(), static_cast<float>((v - k.cy_px) * (1.0 / k.fy_px) * z)) << u << "," << v;
      EXPECT_EQ(p.z(), z);
    }
}

TEST(LiftToCloud, RejectsMismatchedSizes) {
  DepthImage d(10, 10, 1.0f);
  EXPECT_THROW(LiftToCloud(d, kDepthK), std::invalid_argument);
}

TEST(UpsampleDepthBilinear, KeepsAFrontoParallelPlaneExact) {
  const Intrinsics rgb = kDepthK.Scaled(7.5);  // 1920x1440
  DepthImage d(kDepthK.width_px, kDepthK.height_px, 3.0f);
  const DepthImage up = UpsampleDepthBilinear(d, kDepthK, rgb);
  ASSERT_EQ(up.width_px, 1920);
  ASSERT_EQ(up.height_px, 1440);
  for (int v = 0; v < up.height_px; v += 37)
    for (int u = 0; u < up.width_px; u += 41) ASSERT_FLOAT_EQ(up.at(u, v), 3.0f);
}

TEST(UpsampleDepthBilinear, InterpolatesLinearlyBetweenSourcePixels) {
  // Depth linear in u: bilinear interpolation reproduces it at every target pixel inside.
  DepthImage d(kDepthK.width_px, kDepthK.height_px);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u) d.at(u, v) = 1.0f + 0.01f * u;
  const Intrinsics rgb = kDepthK.Scaled(4.0);
  const DepthImage up = UpsampleDepthBilinear(d, kDepthK, rgb);
  for (int ut = 8; ut < up.width_px - 8; ut += 13) {
    const double u_src = kDepthK.cx_px + (ut - rgb.cx_px) * kDepthK.fx_px / rgb.fx_px;
    ASSERT_NEAR(up.at(ut, 300), 1.0 + 0.01 * u_src, 1e-5);
  }
}

// The rule UpsampleDepthBilinear implements, written out plainly: the four neighbours with a
// positive weight and a depth, in order; no value below min_valid_weight, none across a step.
float ReferenceUpsample(const DepthImage& d,
                        const Intrinsics& src,
                        const Intrinsics& dst,
                        const UpsampleParams& p,
                        int ut,
                        int vt) {
  const double u = std::clamp(MapPixel(dst, src, ut, 0.0).x(), 0.0, src.width_px - 1.0);
  const double v = std::clamp(MapPixel(dst, src, 0.0, vt).y(), 0.0, src.height_px - 1.0);
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  const float fu = static_cast<float>(u - std::floor(u)),
              fv = static_cast<float>(v - std::floor(v));
  const float wts[4] = {(1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv};
  const int us[4] = {u0, u0 + 1, u0, u0 + 1}, vs[4] = {v0, v0, v0 + 1, v0 + 1};
  float sum = 0.0f, wsum = 0.0f, zmin = std::numeric_limits<float>::max(), zmax = 0.0f;
  for (int i = 0; i < 4; ++i) {
    if (us[i] >= d.width_px || vs[i] >= d.height_px || wts[i] <= 0.0f) continue;
    const float z = d.at(us[i], vs[i]);
    if (!(z > 0.0f)) continue;
    sum += wts[i] * z;
    wsum += wts[i];
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
  }
  if (wsum < p.min_valid_weight) return 0.0f;
  const float z = sum / wsum;
  if (p.max_relative_step > 0.0 && (zmax - zmin) > p.max_relative_step * z) return 0.0f;
  return z;
}

/// A kDepthK-sized frame: a tenth of the pixels holes (three in ten of them NaN, the rest 0),
/// the others 2 m rising 4 mm a column with a 1.5 m step after column 128, within 1 cm of noise.
DepthImage NoisyDepthWithAStep(uint64_t seed) {
  Random rng(seed);
  DepthImage d(kDepthK.width_px, kDepthK.height_px);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u)
      d.at(u, v) = rng.Uniform() < 0.1
                       ? (rng.Uniform() < 0.3 ? std::numeric_limits<float>::quiet_NaN() : 0.0f)
                       : static_cast<float>(2.0 + 0.004 * u + (u > 128 ? 1.5 : 0.0) +
                                            rng.Uniform(-0.01, 0.01));
  return d;
}

TEST(UpsampleDepthBilinear, EveryPixelAsTheRuleSays) {
  // Noisy depth with holes (0 and NaN) and a step, upsampled 7.5 times (iPhone depth to its colour
  // size) and by an odd factor with a shifted centre, with and without the step test and with
  // other least weights: every target pixel is the rule's value, bit for bit.
  const DepthImage d = NoisyDepthWithAStep(17);
  Intrinsics odd = kDepthK.Scaled(3.3);
  odd.cx_px += 1.7;
  for (const Intrinsics& dst : {kDepthK.Scaled(7.5), odd}) {
    // The weights: the default, and two that no float equals (the test is made in double).
    for (const auto& [step, min_weight] :
         {std::pair{0.0, 0.5}, {0.05, 0.5}, {0.05, 0.3}, {0.0, 0.7}}) {
      UpsampleParams p;
      p.max_relative_step = step;
      p.min_valid_weight = min_weight;
      const DepthImage up = UpsampleDepthBilinear(d, kDepthK, dst, p);
      int mismatches = 0, valid = 0;
      for (int vt = 0; vt < up.height_px; ++vt)
        for (int ut = 0; ut < up.width_px; ++ut) {
          mismatches += up.at(ut, vt) != ReferenceUpsample(d, kDepthK, dst, p, ut, vt);
          valid += up.at(ut, vt) > 0.0f;
        }
      EXPECT_EQ(mismatches, 0) << dst.width_px << " step " << step << " weight " << min_weight;
      EXPECT_GT(valid, up.width_px * up.height_px / 3);
    }
  }
}

TEST(UpsampleDepthBilinear, SkipsHolesAndOptionallyDepthEdges) {
  DepthImage d(kDepthK.width_px, kDepthK.height_px, 2.0f);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 128; u < d.width_px; ++u) d.at(u, v) = 4.0f;
  d.at(50, 50) = 0.0f;
  const Intrinsics rgb = kDepthK.Scaled(2.0);
  const DepthImage plain = UpsampleDepthBilinear(d, kDepthK, rgb);
  // Next to the hole the remaining neighbours carry the value: no zeros blended in.
  EXPECT_FLOAT_EQ(plain.at(102, 101), 2.0f);
  // Where the hole carries most of the weight, the target pixel has no data either.
  EXPECT_EQ(plain.at(101, 100), 0.0f);
  // Across the edge the paper's plain interpolation blends...
  const float across = plain.at(256, 100);
  EXPECT_GT(across, 2.0f);
  EXPECT_LT(across, 4.0f);
  // ... and the edge guard refuses to.
  UpsampleParams p;
  p.max_relative_step = 0.1;
  const DepthImage guarded = UpsampleDepthBilinear(d, kDepthK, rgb, p);
  EXPECT_EQ(guarded.at(256, 100), 0.0f);
  EXPECT_FLOAT_EQ(guarded.at(60, 100), 2.0f);
}

/// Whether two floats are the same bits' worth: equal, or both NaN.
bool Same(float a, float b) { return a == b || (std::isnan(a) && std::isnan(b)); }

/// How many floats differ (not Same), or -1 where the sizes differ.
int Mismatches(const float* a, const float* b, size_t n_a, size_t n_b) {
  if (n_a != n_b) return -1;
  int n = 0;
  for (size_t i = 0; i < n_a; ++i) n += !Same(a[i], b[i]);
  return n;
}
int Mismatches(const std::vector<float>& a, const std::vector<float>& b) {
  return Mismatches(a.data(), b.data(), a.size(), b.size());
}
int Mismatches(const OrganisedCloud& a, const OrganisedCloud& b) {
  return Mismatches(a.points_in_camera.data()->data(),
                    b.points_in_camera.data()->data(),
                    3 * a.points_in_camera.size(),
                    3 * b.points_in_camera.size());
}

TEST(LiftFrame, IsTheDepthUpsampledThenLiftedOrLiftedAsItIsItsValidPixelsCounted) {
  // Noisy depth with holes (0 and NaN) and a step, upsampled (with and without the step test)
  // and lifted in one go: the same depth and points, bit for bit, as UpsampleDepthBilinear then
  // LiftToCloud; without a target grid, the frame itself lifted.
  const DepthImage d = NoisyDepthWithAStep(23);
  Intrinsics odd = kDepthK.Scaled(3.3);
  odd.cy_px -= 2.25;
  for (const Intrinsics& dst : {kDepthK.Scaled(7.5), odd})
    for (const double step : {0.0, 0.05}) {
      UpsampleParams p;
      p.max_relative_step = step;
      const DepthImage up = UpsampleDepthBilinear(d, kDepthK, dst, p);
      const OrganisedCloud expected = LiftToCloud(up, dst);
      const LiftedFrame f = LiftFrame(d, kDepthK, dst, p);
      ASSERT_EQ(f.depth.width_px, dst.width_px);
      ASSERT_EQ(f.depth.height_px, dst.height_px);
      ASSERT_EQ(f.cloud.width_px, dst.width_px);
      ASSERT_EQ(f.cloud.height_px, dst.height_px);
      EXPECT_EQ(f.intrinsics.fx_px, dst.fx_px);
      EXPECT_EQ(Mismatches(f.depth.depth_m, up.depth_m), 0) << dst.width_px << " step " << step;
      EXPECT_EQ(Mismatches(f.cloud, expected), 0) << dst.width_px << " step " << step;
      EXPECT_EQ(f.num_valid_px, up.NumValid());
      EXPECT_EQ(f.ValidPixels(), up.NumValid());
    }
  const LiftedFrame as_is = LiftFrame(d, kDepthK);
  EXPECT_EQ(as_is.num_valid_px, d.NumValid());
  EXPECT_LT(d.NumValid(), d.width_px * d.height_px);  // the holes are not counted
  // A frame put together by hand counts its depth when asked.
  LiftedFrame by_hand;
  by_hand.depth = d;
  EXPECT_EQ(by_hand.num_valid_px, -1);
  EXPECT_EQ(by_hand.ValidPixels(), d.NumValid());
  EXPECT_EQ(Mismatches(as_is.depth.depth_m, d.depth_m), 0);
  EXPECT_EQ(as_is.intrinsics.width_px, kDepthK.width_px);
  EXPECT_EQ(Mismatches(as_is.cloud, LiftToCloud(d, kDepthK)), 0);
}

TEST(UpsampleParams, CheckRejectsBadValues) {
  UpsampleParams p;
  p.min_valid_weight = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = {};
  p.max_relative_step = -1.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

// A tilted plane z = 2 + 0.002 u (metres), sampled at a share of its pixels (seeded).
DepthImage SampledPlane(double share, uint64_t seed) {
  Random rng(seed);
  DepthImage d(kDepthK.width_px, kDepthK.height_px);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u)
      if (rng.Uniform() < share) d.at(u, v) = static_cast<float>(2.0 + 0.002 * u);
  return d;
}

TEST(DensifySparseDepth, FillsScatteredSamplesOnTheirSurface) {
  const DensifyResult r = DensifySparseDepth(SampledPlane(0.2, 5));
  ASSERT_TRUE(r.densified);
  EXPECT_LT(r.connected_fraction, 0.05);
  EXPECT_GT(r.depth.NumValid(), 0.85 * kDepthK.width_px * kDepthK.height_px);
  for (int v = 2; v < kDepthK.height_px - 2; v += 7)
    for (int u = 2; u < kDepthK.width_px - 2; u += 7)
      if (r.depth.valid(u, v)) EXPECT_NEAR(r.depth.at(u, v), 2.0 + 0.002 * u, 0.005);
}

TEST(DensifySparseDepth, LeavesDenseFramesAsTheyAre) {
  const DepthImage d = SampledPlane(0.97, 6);  // a surface with dropout holes
  const DensifyResult r = DensifySparseDepth(d);
  EXPECT_FALSE(r.densified);
  EXPECT_GT(r.connected_fraction, 0.8);
  EXPECT_TRUE(r.depth.empty());  // not copied
  DensifyParams off;
  off.enabled = false;
  EXPECT_FALSE(DensifySparseDepth(SampledPlane(0.2, 5), off).densified);
}

TEST(DensifySparseDepth, DoesNotBridgeADepthEdge) {
  // Samples of a near surface (1 m) left of column 128 and a far one (3 m) right of it.
  DepthImage d = SampledPlane(0.2, 7);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u)
      if (d.valid(u, v)) d.at(u, v) = u < 128 ? 1.0f : 3.0f;
  const DensifyResult r = DensifySparseDepth(d);
  ASSERT_TRUE(r.densified);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u) {
      if (!r.depth.valid(u, v)) continue;
      EXPECT_FLOAT_EQ(r.depth.at(u, v), u < 126 ? 1.0f : u >= 130 ? 3.0f : r.depth.at(u, v));
      EXPECT_TRUE(r.depth.at(u, v) == 1.0f || r.depth.at(u, v) == 3.0f);
    }
}

TEST(DensifySparseDepth, EndsAnEdgeHalfWayBetweenTheSides) {
  // The near surface covers columns 0-127: filled up to its last sample alone, each row would
  // end about 1/0.2 - 1 = 4 columns short on average; filled by the nearest sample it ends
  // near column 127.5 on average.
  DepthImage d = SampledPlane(0.2, 8);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u)
      if (d.valid(u, v)) d.at(u, v) = u < 128 ? 1.0f : 3.0f;
  const DensifyResult r = DensifySparseDepth(d);
  ASSERT_TRUE(r.densified);
  double sum = 0.0;
  int rows = 0;
  for (int v = 2; v + 2 < d.height_px; ++v) {
    int last_near = -1, first_far = d.width_px;
    for (int u = 100; u < 156; ++u) {
      if (!r.depth.valid(u, v)) continue;
      if (r.depth.at(u, v) == 1.0f) last_near = u;
      if (r.depth.at(u, v) == 3.0f && first_far == d.width_px) first_far = u;
    }
    ASSERT_LT(last_near, first_far);
    sum += last_near;
    ++rows;
  }
  EXPECT_NEAR(sum / rows, 127.0, 0.6);
}

TEST(DensifySparseDepth, DoesNotGrowASurfaceIntoAnEmptyBackground) {
  // Samples left of column 128 only (a stem before the sky): no pixel more than one column
  // right of them is filled.
  DepthImage d = SampledPlane(0.2, 9);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 128; u < d.width_px; ++u) d.at(u, v) = 0.0f;
  int last_sample = 0;
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < 128; ++u)
      if (d.valid(u, v)) last_sample = std::max(last_sample, u);
  const DensifyResult r = DensifySparseDepth(d);
  ASSERT_TRUE(r.densified);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = last_sample + 2; u < d.width_px; ++u) EXPECT_FALSE(r.depth.valid(u, v)) << u;
  int filled = 0;  // and the sampled side is filled up to its last samples
  for (int v = 3; v + 3 < d.height_px; ++v) filled += r.depth.valid(124, v);
  EXPECT_GT(filled, 0.9 * (d.height_px - 6));
}

}  // namespace
}  // namespace forsense3d
