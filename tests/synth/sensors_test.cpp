#include "forsense3d/synth/sensors.hpp"

#include <gtest/gtest.h>

namespace forsense3d::synth {
namespace {

TEST(SensorPresets, HaveValidIntrinsicsAndRanges) {
  ASSERT_GE(SensorPresets().size(), 3u);
  for (const SensorPreset& p : SensorPresets()) {
    SCOPED_TRACE(p.name);
    EXPECT_NO_THROW(p.depth.Check());
    if (p.rgb) EXPECT_NO_THROW(p.rgb->Check());
    EXPECT_GT(p.max_range_m, p.min_range_m);
    EXPECT_FALSE(p.description.empty());
  }
}

TEST(SensorPresets, IphoneDepthIsRegisteredToTheRgbStream) {
  const SensorPreset& p = SensorByName("iphone-lidar");
  EXPECT_EQ(p.depth.width_px, 256);
  EXPECT_EQ(p.depth.height_px, 192);
  ASSERT_TRUE(p.rgb.has_value());
  EXPECT_EQ(p.rgb->width_px, 1920);
  EXPECT_EQ(p.rgb->height_px, 1440);
  EXPECT_NEAR(p.depth.fx_px, 1452.0 / 7.5, 1e-9);
  // The same ray through corresponding pixel centres of both streams.
  EXPECT_NEAR(PixelRay(p.depth, 0.0, 0.0).x(), PixelRay(*p.rgb, 3.25, 3.25).x(), 1e-12);
  EXPECT_EQ(p.noise_model, NoiseSpec::Model::kTimeOfFlight);
}

TEST(SensorPresets, D455FieldOfViewIsAboutNinetyDegrees) {
  for (const char* name : {"d455-848x480", "d455-1280x720"}) {
    const SensorPreset& p = SensorByName(name);
    const double hfov = 2.0 * std::atan(0.5 * p.depth.width_px / p.depth.fx_px) * 180.0 / M_PI;
    EXPECT_NEAR(hfov, 88.0, 3.0) << name;
    EXPECT_EQ(p.noise_model, NoiseSpec::Model::kStereo);
  }
}

TEST(SensorByName, UnknownNameListsTheKnownOnes) {
  try {
    SensorByName("kinect");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("d455-848x480"), std::string::npos);
  }
}

}  // namespace
}  // namespace forsense3d::synth
