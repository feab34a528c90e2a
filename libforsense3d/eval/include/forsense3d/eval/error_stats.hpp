// Errors of estimates against their truths: the statistics every accuracy table reports.
#pragma once

#include <vector>

namespace forsense3d {

/// Errors of estimates against truths (pairs with a non-finite member are left out).
struct ErrorStats {
  int n = 0;
  double mae = 0, rmse = 0, bias = 0;  ///< mean |e|, sqrt(mean e^2), mean e; e = est - truth
  double r2 = 0;                       ///< of the least-squares line estimate = a truth + b
  double slope = 0, intercept = 0;     ///< a, b; NaN when the truths do not vary
  double correlation = 0;              ///< Pearson's r; NaN when either side does not vary
};
ErrorStats ComputeErrorStats(const std::vector<double>& estimates,
                             const std::vector<double>& truths);

}  // namespace forsense3d
