// Small robust statistics shared by the stages, the pipeline and the benchmarks. Each median is
// named by what it returns, since they differ on even counts, empty input and NaN.
#pragma once

#include <vector>

namespace forsense3d {

/// The value of rank floor(n / 2) (the upper of the two middle values when n is even), by
/// partial sort; NaN when `values` is empty. The stages' robust steps use it (a value that
/// occurred, cheap on every scan line).
double UpperMedian(std::vector<double> values);

/// The median of the finite values: the middle one, or the mean of the two middle ones when
/// their count is even; NaN when there is none. For tables and summaries.
double MedianOfFinite(std::vector<double> values);

/// The standard deviation a normal distribution of residuals has when `abs_residuals` are their
/// absolute values: 1.4826 x UpperMedian (the median absolute deviation about zero, scaled to
/// be consistent with sigma); NaN when empty. The stages' robust scale.
double MadSigma(std::vector<double> abs_residuals);

/// The same scale from MedianOfFinite of the finite values.
double MadSigmaOfFinite(std::vector<double> abs_residuals);

/// The quartiles of the finite values (QuantileOfSorted at 1/4, 1/2, 3/4); NaN when none.
struct Quartiles {
  double q1 = 0.0, median = 0.0, q3 = 0.0;
};
Quartiles QuartilesOfFinite(std::vector<double> values);

/// Linear interpolation between order statistics of `sorted` (ascending, not empty):
/// position q (n - 1), q in [0, 1].
double QuantileOfSorted(const std::vector<double>& sorted, double q);

}  // namespace forsense3d
