#include "forsense3d/measure/aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/core/robust_stats.hpp"

namespace forsense3d {

constexpr EnumName<AggregateRule> kAggregateRuleNames[] = {
    {AggregateRule::kMedian, "median"},
    {AggregateRule::kMean, "mean"},
    {AggregateRule::kMinimum, "minimum"},
};

const char* ToString(AggregateRule rule) { return NameOf(kAggregateRuleNames, rule); }

AggregateRule ParseAggregateRule(const std::string& name) {
  return ValueOf(kAggregateRuleNames, name, "aggregation rule");
}

Aggregate AggregateIqr(const std::vector<double>& values, AggregateRule rule, double k) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Aggregate a;
  a.value = a.lower = a.upper = std::numeric_limits<double>::quiet_NaN();
  a.kept.assign(values.size(), 0);
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  a.num_input = static_cast<int>(v.size());
  if (v.empty()) return a;
  std::sort(v.begin(), v.end());
  a.q1 = QuantileOfSorted(v, 0.25);
  a.q3 = QuantileOfSorted(v, 0.75);
  if (v.size() < 4) {
    a.lower = -kInf;
    a.upper = kInf;
  } else {
    const double iqr = a.q3 - a.q1;
    a.lower = a.q1 - k * iqr;
    a.upper = a.q3 + k * iqr;
  }
  std::vector<double> used;
  for (double x : v)
    if (x >= a.lower && x <= a.upper) used.push_back(x);
  for (size_t i = 0; i < values.size(); ++i)
    a.kept[i] = std::isfinite(values[i]) && values[i] >= a.lower && values[i] <= a.upper;
  a.num_used = static_cast<int>(used.size());
  a.num_dropped = a.num_input - a.num_used;
  double mean = 0.0;
  for (double x : used) mean += x;
  mean /= static_cast<double>(used.size());
  double ss = 0.0;
  for (double x : used) ss += (x - mean) * (x - mean);
  a.spread = used.size() > 1 ? std::sqrt(ss / static_cast<double>(used.size() - 1)) : 0.0;
  switch (rule) {
    case AggregateRule::kMean:
      a.value = mean;
      break;
    case AggregateRule::kMinimum:
      a.value = used.front();
      break;
    case AggregateRule::kMedian:
      a.value = QuantileOfSorted(used, 0.5);
      break;
  }
  return a;
}

}  // namespace forsense3d
