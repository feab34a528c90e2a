#include "forsense3d/core/robust_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace forsense3d {

double UpperMedian(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double MedianOfFinite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// 1 / Phi^-1(3/4): the median absolute deviation of a normal distribution is 0.6745 sigma.
constexpr double kMadToSigma = 1.4826;

double MadSigma(std::vector<double> abs_residuals) {
  return kMadToSigma * UpperMedian(std::move(abs_residuals));
}

double MadSigmaOfFinite(std::vector<double> abs_residuals) {
  return kMadToSigma * MedianOfFinite(std::move(abs_residuals));
}

Quartiles QuartilesOfFinite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  Quartiles q;
  if (v.empty()) {
    q.q1 = q.median = q.q3 = std::numeric_limits<double>::quiet_NaN();
    return q;
  }
  std::sort(v.begin(), v.end());
  q.q1 = QuantileOfSorted(v, 0.25);
  q.median = QuantileOfSorted(v, 0.5);
  q.q3 = QuantileOfSorted(v, 0.75);
  return q;
}

double QuantileOfSorted(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < sorted.size() ? sorted[i] * (1.0 - f) + sorted[i + 1] * f : sorted[i];
}

}  // namespace forsense3d
