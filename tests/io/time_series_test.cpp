// The private io/time_series.hpp: one sort, one nearest-in-time search and one window for the
// recording readers.
#include "time_series.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <random>
#include <string>

namespace forsense3d::detail {
namespace {

TEST(TimeSeries, SortByTimeKeepsTheOrderOfEqualTimes) {
  TimeSeries<uint64_t, std::string> s = {{30, "c"}, {10, "a1"}, {20, "b"}, {10, "a2"}};
  SortByTime(&s);
  const TimeSeries<uint64_t, std::string> want = {{10, "a1"}, {10, "a2"}, {20, "b"}, {30, "c"}};
  EXPECT_EQ(s, want);
}

TEST(TimeSeries, NearestWithinAgreesWithAScanOfEveryEntry) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<uint64_t> time(0, 1000);
  for (int trial = 0; trial < 200; ++trial) {
    TimeSeries<uint64_t, int> s;
    const int n = trial % 12;
    for (int i = 0; i < n; ++i) s.emplace_back(time(rng), i);
    SortByTime(&s);
    const uint64_t t = time(rng), tolerance = trial % 3 == 0 ? 0 : 40;
    std::optional<size_t> want;
    for (size_t i = 0; i < s.size(); ++i) {  // the later of two equally near
      const uint64_t gap = TimeGap(s[i].first, t);
      if (gap <= tolerance && (!want || gap <= TimeGap(s[*want].first, t))) want = i;
    }
    const std::optional<size_t> got = NearestWithin(s, t, tolerance);
    ASSERT_EQ(got.has_value(), want.has_value()) << "trial " << trial;
    if (got) EXPECT_EQ(TimeGap(s[*got].first, t), TimeGap(s[*want].first, t));
  }
}

TEST(TimeSeries, NearestWithinOnSecondsAndAnEmptySeries) {
  const TimeSeries<double, char> s = {{1.00, 'a'}, {1.05, 'b'}, {2.00, 'c'}};
  EXPECT_EQ(NearestWithin(s, 1.04, 0.02), std::optional<size_t>(1));
  EXPECT_EQ(NearestWithin(s, 1.50, 0.02), std::nullopt);
  EXPECT_EQ(NearestWithin(s, 2.01, 0.02), std::optional<size_t>(2));
  EXPECT_EQ(NearestWithin(TimeSeries<double, char>(), 1.0, 1.0), std::nullopt);
}

TEST(TimeSeries, TheWindowTakesBothEndsAndDoesNotWrapAtTimeZero) {
  const TimeSeries<uint64_t, int> s = {{0, 0}, {5, 1}, {10, 2}, {15, 3}, {30, 4}};
  EXPECT_EQ(WithinWindow(s, uint64_t{10}, uint64_t{5}), (std::pair<size_t, size_t>(1, 4)));
  EXPECT_EQ(WithinWindow(s, uint64_t{2}, uint64_t{5}), (std::pair<size_t, size_t>(0, 2)));
  EXPECT_EQ(WithinWindow(s, uint64_t{22}, uint64_t{3}), (std::pair<size_t, size_t>(4, 4)));
}

TEST(TimeSeries, SumOverWindowLeavesOutTheSamplesThatGiveNone) {
  const TimeSeries<double, Eigen::Vector3d> s = {{0.0, Eigen::Vector3d(1, 0, 0)},
                                                 {0.1, Eigen::Vector3d(0, 2, 0)},
                                                 {0.2, Eigen::Vector3d(0, 0, -9)},
                                                 {0.9, Eigen::Vector3d(5, 5, 5)}};
  const auto [sum, n] =
      SumOverWindow(s, 0.1, 0.15, [](const Eigen::Vector3d& a) -> std::optional<Eigen::Vector3d> {
        if (a.norm() > 8.0) return std::nullopt;
        return a;
      });
  EXPECT_EQ(n, 2);
  EXPECT_EQ(sum, Eigen::Vector3d(1, 2, 0));
}

}  // namespace
}  // namespace forsense3d::detail
