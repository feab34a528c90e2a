// Per-tree values from per-frame values: outliers out by the 1.5 IQR rule, then one value
// (the ForSense paper's rule over a walk-by's frames).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace forsense3d {

enum class AggregateRule {
  kMedian,   ///< the point-cloud method's default
  kMean,     ///< the ForSense paper's rule for diameters
  kMinimum,  ///< the ForSense paper's rule for straightness
};
const char* ToString(AggregateRule rule);  ///< "median", "mean", "minimum"
/// One of those names; throws std::invalid_argument otherwise.
AggregateRule ParseAggregateRule(const std::string& name);

struct Aggregate {
  double value = std::numeric_limits<double>::quiet_NaN();  ///< NaN when no value was given
  int num_input = 0;                                        ///< finite values given
  int num_used = 0;                                         ///< inside [lower, upper]
  int num_dropped = 0;                                      ///< outside it
  double q1 = std::numeric_limits<double>::quiet_NaN();     ///< quartiles (linear interpolation
  double q3 = std::numeric_limits<double>::quiet_NaN();     ///< between order statistics)
  /// The bounds Q1 - k IQR and Q3 + k IQR; -inf and +inf with fewer than 4 values (none is
  /// dropped then), NaN with none.
  double lower = std::numeric_limits<double>::quiet_NaN();
  double upper = std::numeric_limits<double>::quiet_NaN();
  /// Per value given, in order: 1 when it was used (finite and within the bounds).
  std::vector<uint8_t> kept;
  double spread = 0.0;  ///< standard deviation of the used values (0 for one value)
};

/// Drops values outside [Q1 - k IQR, Q3 + k IQR] (non-finite values are ignored) and applies
/// `rule` to the rest. With fewer than 4 values no value is dropped.
Aggregate AggregateIqr(const std::vector<double>& values, AggregateRule rule, double k = 1.5);

}  // namespace forsense3d
