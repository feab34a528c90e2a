#include "forsense3d/measure/aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace forsense3d {
namespace {

double Quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < sorted.size() ? sorted[i] * (1.0 - f) + sorted[i + 1] * f : sorted[i];
}

}  // namespace

Aggregate AggregateIqr(const std::vector<double>& values, AggregateRule rule, double k) {
  Aggregate a;
  a.value = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  a.num_input = static_cast<int>(v.size());
  if (v.empty()) return a;
  std::sort(v.begin(), v.end());
  a.q1 = Quantile(v, 0.25);
  a.q3 = Quantile(v, 0.75);
  std::vector<double> used;
  if (v.size() < 4) {
    used = v;
  } else {
    const double iqr = a.q3 - a.q1, lo = a.q1 - k * iqr, hi = a.q3 + k * iqr;
    for (double x : v)
      if (x >= lo && x <= hi) used.push_back(x);
  }
  a.num_used = static_cast<int>(used.size());
  a.num_dropped = a.num_input - a.num_used;
  double mean = 0.0;
  for (double x : used) mean += x;
  mean /= static_cast<double>(used.size());
  double ss = 0.0;
  for (double x : used) ss += (x - mean) * (x - mean);
  a.spread = used.size() > 1 ? std::sqrt(ss / static_cast<double>(used.size() - 1)) : 0.0;
  switch (rule) {
    case AggregateRule::kMean: a.value = mean; break;
    case AggregateRule::kMinimum: a.value = used.front(); break;
    case AggregateRule::kMedian: a.value = Quantile(used, 0.5); break;
  }
  return a;
}

}  // namespace forsense3d
