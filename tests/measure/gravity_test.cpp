#include "forsense3d/measure/gravity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace forsense3d {
namespace {

TEST(CameraTiltDeg, PitchRollAndPortrait) {
  const double d = M_PI / 180.0;
  EXPECT_NEAR(CameraTiltDeg({0, 1, 0}), 0.0, 1e-9);
  EXPECT_NEAR(CameraTiltDeg({1, 0, 0}), 0.0, 1e-9);                                 // portrait
  EXPECT_NEAR(CameraTiltDeg({0, std::cos(20 * d), std::sin(20 * d)}), 20.0, 1e-9);  // pitch
  EXPECT_NEAR(CameraTiltDeg({std::sin(10 * d), std::cos(10 * d), 0}), 10.0, 1e-9);  // roll
  EXPECT_NEAR(CameraTiltDeg({-std::cos(15 * d), 0, -std::sin(15 * d)}), 15.0, 1e-9);
}

TEST(GravityOrigin, NamesRoundTrip) {
  for (GravityOrigin o : {GravityOrigin::kGiven,
                          GravityOrigin::kGround,
                          GravityOrigin::kStemAxis,
                          GravityOrigin::kAssumed,
                          GravityOrigin::kNone})
    EXPECT_EQ(ParseGravityOrigin(ToString(o)), o);
  EXPECT_STREQ(ToString(GravityOrigin::kGiven), "recording");
  EXPECT_STREQ(ToString(GravityOrigin::kStemAxis), "stem_axis");
  // The names of results written before the scene's estimate.
  EXPECT_EQ(ParseGravityOrigin("given"), GravityOrigin::kGiven);
  EXPECT_EQ(ParseGravityOrigin("dominant_plane"), GravityOrigin::kGround);
  EXPECT_EQ(ParseGravityOrigin("image_axis"), GravityOrigin::kAssumed);
  EXPECT_THROW(ParseGravityOrigin("up"), std::invalid_argument);
  EXPECT_TRUE(std::isnan(CameraTiltDeg(Eigen::Vector3d::Zero())));
}

}  // namespace
}  // namespace forsense3d
