// Per-tree values from per-frame values: outliers out by the 1.5 IQR rule, then one value.
#pragma once

#include <vector>

namespace forsense3d {

enum class AggregateRule {
  kMedian,   ///< the point-cloud method's default
  kMean,     ///< seed 000 for diameters
  kMinimum,  ///< seed 000 for straightness
};

struct Aggregate {
  double value = 0.0;         ///< NaN when no value was given
  int num_input = 0;          ///< finite values given
  int num_used = 0;           ///< inside [Q1 - k IQR, Q3 + k IQR]
  int num_dropped = 0;        ///< outside it
  double q1 = 0.0, q3 = 0.0;  ///< quartiles (linear interpolation between order statistics)
  double spread = 0.0;        ///< standard deviation of the used values (0 for one value)
};

/// Drops values outside [Q1 - k IQR, Q3 + k IQR] (non-finite values are ignored) and applies
/// `rule` to the rest. With fewer than 4 values no value is dropped.
Aggregate AggregateIqr(const std::vector<double>& values, AggregateRule rule, double k = 1.5);

}  // namespace forsense3d
