#include "forsense3d/synth/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forsense3d/synth/raycast.hpp"
#include "forsense3d/synth/sensors.hpp"

namespace forsense3d::synth {
namespace {

// A wall facing the camera at depth z fills the frame.
DepthImage WallDepth(const Intrinsics& k, double z_m) {
  Scene s;
  s.walls.push_back({Eigen::Vector3d(0.0, z_m, 0.0), Eigen::Vector3d(0.0, -1.0, 0.0)});
  s.ground.enabled = false;
  s.camera.position_m = Eigen::Vector3d(0.0, 0.0, 1.0);
  const SceneGeometry g(s);
  return g.Render(CameraPose::FromAngles({0.0, 0.0, 1.0}, 90.0, 0.0, 0.0), k).depth;
}

struct Stats {
  double mean = 0.0, stddev = 0.0;
  int n = 0;
};

Stats MeasuredError(const DepthImage& noisy, const DepthImage& exact) {
  double sum = 0.0, sum2 = 0.0;
  Stats s;
  for (size_t i = 0; i < noisy.depth_m.size(); ++i) {
    if (!(noisy.depth_m[i] > 0.0f)) continue;
    const double e = double(noisy.depth_m[i]) - exact.depth_m[i];
    sum += e;
    sum2 += e * e;
    ++s.n;
  }
  s.mean = sum / s.n;
  s.stddev = std::sqrt(sum2 / s.n - s.mean * s.mean);
  return s;
}

TEST(StereoNoise, FlatWallStandardDeviationMatchesTheModel) {
  const SensorPreset& sensor = SensorByName("d455-848x480");
  const NoiseSpec noise = ResolveNoise(NoiseSpec{}, sensor);
  ASSERT_EQ(noise.model, NoiseSpec::Model::kStereo);
  for (double z : {1.0, 2.0, 4.0}) {
    SCOPED_TRACE(z);
    const DepthImage exact = WallDepth(sensor.depth, z);
    Random rng(1000 + static_cast<uint64_t>(z));
    const DepthImage noisy = ApplySensorNoise(exact, sensor.depth, noise, rng);
    const Stats s = MeasuredError(noisy, exact);
    // The oblique wall pixels off-centre are further than z: compare per-pixel model sigma.
    double model2 = 0.0;
    int n = 0;
    for (size_t i = 0; i < exact.depth_m.size(); ++i)
      if (noisy.depth_m[i] > 0.0f) {
        const double sz = StereoDepthSigma(exact.depth_m[i], sensor.depth.fx_px, noise);
        model2 += sz * sz;
        ++n;
      }
    const double model = std::sqrt(model2 / n);
    EXPECT_NEAR(s.stddev, model, 0.2 * model);
    EXPECT_NEAR(model, z * z * 0.08 / (425.0 * 0.095), 1e-12);  // a wall facing the camera
    EXPECT_LT(std::abs(s.mean), 0.2 * model);
    EXPECT_GT(s.n, static_cast<int>(0.95 * exact.depth_m.size()));  // holes are rare
  }
}

TEST(TimeOfFlightNoise, FlatWallStandardDeviationIsAboutOneCentimetre) {
  const SensorPreset& sensor = SensorByName("iphone-lidar");
  const NoiseSpec noise = ResolveNoise(NoiseSpec{}, sensor);
  ASSERT_EQ(noise.model, NoiseSpec::Model::kTimeOfFlight);
  for (double z : {1.0, 2.0, 4.0}) {
    SCOPED_TRACE(z);
    const DepthImage exact = WallDepth(sensor.depth, z);
    Random rng(2000 + static_cast<uint64_t>(z));
    const Stats s = MeasuredError(ApplySensorNoise(exact, sensor.depth, noise, rng), exact);
    EXPECT_NEAR(s.stddev, TimeOfFlightDepthSigma(z, noise), 0.2 * 0.01);
  }
}

TEST(TimeOfFlightNoise, IsSpatiallySmoothed) {
  const SensorPreset& sensor = SensorByName("iphone-lidar");
  const NoiseSpec noise = ResolveNoise(NoiseSpec{}, sensor);
  const DepthImage exact = WallDepth(sensor.depth, 2.0);
  Random rng(5);
  const DepthImage noisy = ApplySensorNoise(exact, sensor.depth, noise, rng);
  // Neighbouring errors are correlated: the lag-1 correlation of a sigma = 1 px Gaussian
  // smoothing of white noise is exp(-1/4) ~ 0.78.
  double sxy = 0.0, sxx = 0.0;
  for (int v = 10; v < 180; ++v)
    for (int u = 10; u < 240; ++u) {
      const double a = noisy.at(u, v) - exact.at(u, v), b = noisy.at(u + 1, v) - exact.at(u + 1, v);
      sxy += a * b;
      sxx += a * a;
    }
  EXPECT_NEAR(sxy / sxx, std::exp(-0.25), 0.08);
}

TEST(ApplySensorNoise, NoneKeepsExactDepthButAppliesRangeLimits) {
  const Intrinsics k = SensorByName("d455-848x480").depth;
  DepthImage exact = WallDepth(k, 2.0);
  exact.at(5, 5) = 0.3f;   // closer than the minimum range
  exact.at(6, 5) = 11.0f;  // beyond the maximum
  NoiseSpec none;
  none.model = NoiseSpec::Model::kNone;
  none.min_range_m = 0.4;
  none.max_range_m = 10.0;
  Random rng(1);
  const DepthImage out = ApplySensorNoise(exact, k, none, rng);
  EXPECT_EQ(out.at(5, 5), 0.0f);
  EXPECT_EQ(out.at(6, 5), 0.0f);
  EXPECT_EQ(out.at(100, 100), exact.at(100, 100));
}

TEST(StereoNoise, ShadowsTheBackgroundLeftOfAForegroundEdgeAndMixesEdges) {
  const Intrinsics k = SensorByName("d455-848x480").depth;
  DepthImage exact(k.width_px, k.height_px, 6.0f);
  for (int v = 0; v < k.height_px; ++v)
    for (int u = 400; u < 500; ++u) exact.at(u, v) = 2.0f;
  NoiseSpec s = ResolveNoise(NoiseSpec{}, SensorByName("d455-848x480"));
  s.subpixel_px = 0.0;
  s.hole_fraction = 0.0;
  s.flying_pixel_prob = 1.0;
  Random rng(3);
  const DepthImage out = ApplySensorNoise(exact, k, s, rng);
  // Band width f B (1/2 - 1/6) = 425 * 0.095 / 3 = 13.5 px: pixels 386..399 have no data.
  const int v = 200;
  for (int u = 386; u <= 399; ++u) EXPECT_EQ(out.at(u, v), 0.0f) << u;
  EXPECT_FLOAT_EQ(out.at(384, v), 6.0f);
  // The right edge is not shadowed; both its sides become mixed pixels.
  EXPECT_GT(out.at(499, v), 2.0f);
  EXPECT_LT(out.at(500, v), 6.0f);
  EXPECT_FLOAT_EQ(out.at(450, v), 2.0f);
}

TEST(ApplySensorNoise, IsDeterministicForAGivenSeed) {
  const SensorPreset& sensor = SensorByName("d455-848x480");
  const NoiseSpec noise = ResolveNoise(NoiseSpec{}, sensor);
  const DepthImage exact = WallDepth(sensor.depth, 3.0);
  Random a(77), b(77), c(78);
  const DepthImage x = ApplySensorNoise(exact, sensor.depth, noise, a);
  EXPECT_EQ(x.depth_m, ApplySensorNoise(exact, sensor.depth, noise, b).depth_m);
  EXPECT_NE(x.depth_m, ApplySensorNoise(exact, sensor.depth, noise, c).depth_m);
}

}  // namespace
}  // namespace forsense3d::synth
