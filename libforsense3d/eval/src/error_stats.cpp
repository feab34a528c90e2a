#include "forsense3d/eval/error_stats.hpp"

#include <cmath>
#include <limits>

namespace forsense3d {

ErrorStats ComputeErrorStats(const std::vector<double>& est, const std::vector<double>& truth) {
  ErrorStats s;
  std::vector<double> x, y;
  for (size_t i = 0; i < est.size() && i < truth.size(); ++i)
    if (std::isfinite(est[i]) && std::isfinite(truth[i])) {
      x.push_back(truth[i]);
      y.push_back(est[i]);
    }
  s.n = static_cast<int>(x.size());
  s.slope = s.intercept = s.correlation = s.r2 = std::numeric_limits<double>::quiet_NaN();
  if (s.n == 0) {
    s.mae = s.rmse = s.bias = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  double mx = 0, my = 0;
  for (int i = 0; i < s.n; ++i) {
    const double e = y[i] - x[i];
    s.mae += std::abs(e);
    s.rmse += e * e;
    s.bias += e;
    mx += x[i];
    my += y[i];
  }
  s.mae /= s.n;
  s.rmse = std::sqrt(s.rmse / s.n);
  s.bias /= s.n;
  mx /= s.n;
  my /= s.n;
  double sxx = 0, syy = 0, sxy = 0;
  for (int i = 0; i < s.n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (s.n >= 2 && sxx > 1e-12) {
    s.slope = sxy / sxx;
    s.intercept = my - s.slope * mx;
    if (syy > 1e-12) {
      s.correlation = sxy / std::sqrt(sxx * syy);
      s.r2 = s.correlation * s.correlation;  // of the least-squares line
    } else {
      s.r2 = 0.0;  // constant estimates: the line explains nothing
    }
  }
  return s;
}

}  // namespace forsense3d
