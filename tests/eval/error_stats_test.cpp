#include "forsense3d/eval/error_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace forsense3d {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(ComputeErrorStats, HandComputedValues) {
  // e = 1, 2, 3: MAE 2, RMSE sqrt(14/3), bias 2; estimate = 2 truth exactly.
  const ErrorStats s = ComputeErrorStats({2, 4, 6}, {1, 2, 3});
  EXPECT_EQ(s.n, 3);
  EXPECT_DOUBLE_EQ(s.mae, 2.0);
  EXPECT_NEAR(s.rmse, std::sqrt(14.0 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.bias, 2.0);
  EXPECT_NEAR(s.slope, 2.0, 1e-12);
  EXPECT_NEAR(s.intercept, 0.0, 1e-12);
  EXPECT_NEAR(s.correlation, 1.0, 1e-12);
  EXPECT_NEAR(s.r2, 1.0, 1e-12);
  // Missing estimates are left out; an anti-correlated pair.
  const ErrorStats t = ComputeErrorStats({3, kNan, 1}, {1, 5, 3});
  EXPECT_EQ(t.n, 2);
  EXPECT_DOUBLE_EQ(t.mae, 2.0);
  EXPECT_DOUBLE_EQ(t.bias, 0.0);
  EXPECT_NEAR(t.correlation, -1.0, 1e-12);
  EXPECT_NEAR(t.slope, -1.0, 1e-12);
  // Constant truth: no line.
  const ErrorStats u = ComputeErrorStats({1, 2}, {1, 1});
  EXPECT_TRUE(std::isnan(u.slope));
  EXPECT_TRUE(std::isnan(ComputeErrorStats({}, {}).mae));
}

}  // namespace
}  // namespace forsense3d
