#include "forsense3d/core/robust_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forsense3d {
namespace {

TEST(UpperMedian, TakesTheUpperMiddleValue) {
  EXPECT_DOUBLE_EQ(UpperMedian({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(UpperMedian({4, 1, 3, 2}), 3.0);  // not 2.5
  EXPECT_TRUE(std::isnan(UpperMedian({})));
}

TEST(MedianOfFinite, AveragesTheMiddlePairAndSkipsNan) {
  EXPECT_DOUBLE_EQ(MedianOfFinite({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(MedianOfFinite({NAN, 5, 1, INFINITY, 3}), 3.0);
  EXPECT_TRUE(std::isnan(MedianOfFinite({NAN})));
}

TEST(QuartilesOfFinite, InterpolatesBetweenOrderStatistics) {
  const Quartiles q = QuartilesOfFinite({10, 10, 11, 11, 11, 12, 12, 30, NAN});
  EXPECT_NEAR(q.q1, 10.75, 1e-12);
  EXPECT_NEAR(q.median, 11.0, 1e-12);
  EXPECT_NEAR(q.q3, 12.0, 1e-12);
  EXPECT_DOUBLE_EQ(QuantileOfSorted({1.0, 2.0}, 0.5), 1.5);
  EXPECT_TRUE(std::isnan(QuartilesOfFinite({}).median));
}

}  // namespace
}  // namespace forsense3d
