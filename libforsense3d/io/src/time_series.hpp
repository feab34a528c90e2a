// Time-stamped values of a recording (private to io/): poses, colour images, accelerometer
// samples, as (time, value) pairs sorted by time. One sort, one nearest-in-time search and one
// window for every reader, whatever its clock (nanoseconds as uint64_t, seconds as double).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

namespace forsense3d::detail {

template <class T, class V>
using TimeSeries = std::vector<std::pair<T, V>>;

/// Sorts `series` by time; entries of equal times keep their order.
template <class T, class V>
void SortByTime(TimeSeries<T, V>* series) {
  std::stable_sort(series->begin(), series->end(), [](const auto& a, const auto& b) {
    return a.first < b.first;
  });
}

/// |a - b|, without wrapping for unsigned clocks.
template <class T>
T TimeGap(T a, T b) {
  return a > b ? a - b : b - a;
}

/// The index of the entry of `series` (sorted by time) nearest `t`, if it is within `tolerance`
/// of it; the later of two equally near. By binary search.
template <class T, class V>
std::optional<size_t> NearestWithin(const TimeSeries<T, V>& series, T t, T tolerance) {
  const auto after = std::lower_bound(
      series.begin(), series.end(), t, [](const auto& e, T v) { return e.first < v; });
  std::optional<size_t> best;
  T best_gap = tolerance;
  if (after != series.begin() && TimeGap((after - 1)->first, t) <= best_gap) {
    best = static_cast<size_t>(after - 1 - series.begin());
    best_gap = TimeGap((after - 1)->first, t);
  }
  if (after != series.end() && TimeGap(after->first, t) <= best_gap)
    best = static_cast<size_t>(after - series.begin());
  return best;
}

/// The indices [first, last) of the entries of `series` (sorted by time) whose times lie within
/// `half_window` of `t`, both ends included.
template <class T, class V>
std::pair<size_t, size_t> WithinWindow(const TimeSeries<T, V>& series, T t, T half_window) {
  T from = t - half_window;
  if constexpr (std::is_unsigned_v<T>) from = t > half_window ? t - half_window : T(0);
  const auto lo = std::lower_bound(
      series.begin(), series.end(), from, [](const auto& e, T v) { return e.first < v; });
  auto hi = lo;
  while (hi != series.end() && hi->first <= t + half_window) ++hi;
  return {static_cast<size_t>(lo - series.begin()), static_cast<size_t>(hi - series.begin())};
}

/// The sum of `sample(value)` over the entries within `half_window` of `t`, and how many
/// entries gave one (`sample` returns std::nullopt for a value that is left out): the
/// accelerometer's window mean, up to its length.
template <class T, class V, class F>
std::pair<Eigen::Vector3d, int> SumOverWindow(const TimeSeries<T, V>& series,
                                              T t,
                                              T half_window,
                                              F sample) {
  const auto [first, last] = WithinWindow(series, t, half_window);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = first; i < last; ++i) {
    const std::optional<Eigen::Vector3d> v = sample(series[i].second);
    if (v) sum += *v, ++n;
  }
  return {sum, n};
}

}  // namespace forsense3d::detail
