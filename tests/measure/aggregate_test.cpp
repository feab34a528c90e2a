#include "forsense3d/measure/aggregate.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forsense3d {
namespace {

TEST(AggregateIqr, DropsValuesOutsideOneAndAHalfIqr) {
  // Q1 = 10.75, Q3 = 12 (linear interpolation), IQR 1.25: keep [8.875, 13.875].
  const std::vector<double> v = {10, 10, 11, 11, 11, 12, 12, 30};
  const Aggregate mean = AggregateIqr(v, AggregateRule::kMean);
  EXPECT_NEAR(mean.q1, 10.75, 1e-12);
  EXPECT_NEAR(mean.q3, 12.0, 1e-12);
  EXPECT_EQ(mean.num_input, 8);
  EXPECT_EQ(mean.num_used, 7);
  EXPECT_EQ(mean.num_dropped, 1);
  EXPECT_NEAR(mean.value, 77.0 / 7.0, 1e-12);
  EXPECT_NEAR(AggregateIqr(v, AggregateRule::kMedian).value, 11.0, 1e-12);
  EXPECT_NEAR(AggregateIqr(v, AggregateRule::kMinimum).value, 10.0, 1e-12);
}

TEST(AggregateIqr, DropsLowOutliersToo) {
  const std::vector<double> v = {0.95, 0.96, 0.96, 0.97, 0.5};
  const Aggregate a = AggregateIqr(v, AggregateRule::kMinimum);
  EXPECT_EQ(a.num_dropped, 1);
  EXPECT_NEAR(a.value, 0.95, 1e-12);
}

TEST(AggregateIqr, FewValuesAreKeptAndNonFiniteIgnored) {
  const Aggregate a = AggregateIqr({1.0, 50.0, NAN}, AggregateRule::kMean);
  EXPECT_EQ(a.num_input, 2);
  EXPECT_EQ(a.num_used, 2);
  EXPECT_NEAR(a.value, 25.5, 1e-12);
  EXPECT_TRUE(std::isnan(AggregateIqr({}, AggregateRule::kMedian).value));
}

}  // namespace
}  // namespace forsense3d
