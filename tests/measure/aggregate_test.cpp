#include "forsense3d/measure/aggregate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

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

TEST(AggregateIqr, ReportsItsBoundsAndWhichValuesItKept) {
  const std::vector<double> v = {10, 10, 11, NAN, 11, 11, 12, 12, 30};
  const Aggregate a = AggregateIqr(v, AggregateRule::kMean);
  EXPECT_NEAR(a.lower, 10.75 - 1.5 * 1.25, 1e-12);
  EXPECT_NEAR(a.upper, 12.0 + 1.5 * 1.25, 1e-12);
  ASSERT_EQ(a.kept.size(), v.size());
  EXPECT_EQ(a.kept, (std::vector<uint8_t>{1, 1, 1, 0, 1, 1, 1, 1, 0}));  // NaN and 30 left out
  // Fewer than four values: nothing is dropped, the bounds are open.
  const Aggregate few = AggregateIqr({1.0, 50.0}, AggregateRule::kMedian);
  EXPECT_TRUE(std::isinf(few.lower) && few.lower < 0.0);
  EXPECT_TRUE(std::isinf(few.upper) && few.upper > 0.0);
  EXPECT_EQ(few.kept, (std::vector<uint8_t>{1, 1}));
  const Aggregate none = AggregateIqr({}, AggregateRule::kMedian);
  EXPECT_TRUE(std::isnan(none.lower));
  EXPECT_TRUE(none.kept.empty());
}

TEST(AggregateRule, NamesRoundTrip) {
  for (AggregateRule r : {AggregateRule::kMedian, AggregateRule::kMean, AggregateRule::kMinimum})
    EXPECT_EQ(ParseAggregateRule(ToString(r)), r);
  EXPECT_THROW(ParseAggregateRule("mode"), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
