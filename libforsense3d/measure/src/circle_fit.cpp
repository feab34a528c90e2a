#include "forsense3d/measure/circle_fit.hpp"

#include <ceres/cost_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <glog/logging.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "forsense3d/core/robust_stats.hpp"

namespace forsense3d {

void CircleFitParams::Check() const {
  if (!(loss_scale_m > 0.0)) throw std::invalid_argument("CircleFitParams: loss_scale_m > 0");
  if (max_iterations < 1) throw std::invalid_argument("CircleFitParams: max_iterations >= 1");
}

namespace {

/// Ceres writes a step whose normal equations it cannot factor (Levenberg-Marquardt then
/// retries with more damping; a fit whose radius runs away on a nearly straight run of points
/// does this) as a glog warning on stderr, which means nothing to the command line's user: the
/// fit's result says what came of it. glog's warnings and infos are not written from the first
/// fit on; its errors are.
void QuietSolverWarnings() {
  static const bool quiet = [] {
    if (FLAGS_minloglevel < google::GLOG_ERROR) FLAGS_minloglevel = google::GLOG_ERROR;
    return true;
  }();
  (void)quiet;
}

// Every point's radial residual r = |p - c| - R under the Cauchy loss
// rho(r^2) = s^2 log(1 + r^2 / s^2), as one block of residuals
// f = sign(r) sqrt(rho(r^2)), whose sum of squares is the robust cost itself, with exact
// derivatives df/dtheta = (r / (f (1 + r^2 / s^2))) dr/dtheta (-> dr/dtheta as r -> 0). One
// block instead of one per point: the same minimum at a fraction of the solver's bookkeeping.
class RobustRadialResiduals final : public ceres::CostFunction {
 public:
  RobustRadialResiduals(const std::vector<Eigen::Vector2d>& points, double scale_m)
      : points_(points), s2_(scale_m * scale_m) {
    set_num_residuals(static_cast<int>(points.size()));
    mutable_parameter_block_sizes()->push_back(2);
    mutable_parameter_block_sizes()->push_back(1);
  }
  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const double cx = parameters[0][0], cz = parameters[0][1], radius = parameters[1][0];
    // The solver evaluates a step's residuals alone, then (the step taken) their derivatives
    // at the same point: those reuse the residuals' square roots and logarithm.
    const bool cached =
        jacobians && cx == cached_at_[0] && cz == cached_at_[1] && radius == cached_at_[2];
    if (!jacobians) {
      cache_.resize(2 * points_.size());
      cached_at_[0] = cx, cached_at_[1] = cz, cached_at_[2] = radius;
    }
    for (size_t i = 0; i < points_.size(); ++i) {
      const double dx = points_[i].x() - cx, dz = points_[i].y() - cz;
      double rho, f;
      if (cached) {
        rho = cache_[2 * i];
        f = cache_[2 * i + 1];
      } else {
        rho = std::sqrt(dx * dx + dz * dz);
        const double r = rho - radius;
        f = std::copysign(std::sqrt(s2_ * std::log1p(r * r / s2_)), r);
      }
      residuals[i] = f;
      if (!jacobians) {
        cache_[2 * i] = rho;
        cache_[2 * i + 1] = f;
        continue;
      }
      const double r = rho - radius;
      const double scale = std::abs(f) > 1e-12 ? r / (f * (1.0 + r * r / s2_)) : 1.0;
      const double inv = rho > 0.0 ? scale / rho : 0.0;
      if (jacobians[0]) {
        jacobians[0][2 * i] = -dx * inv;
        jacobians[0][2 * i + 1] = -dz * inv;
      }
      if (jacobians[1]) jacobians[1][i] = -scale;
    }
    return true;
  }

 private:
  const std::vector<Eigen::Vector2d>& points_;
  double s2_;
  // The last residuals-only evaluation: its point (cx, cz, R) and each point's |p - c| and f.
  mutable std::vector<double> cache_;
  // NaN before the first: no point equals it.
  mutable double cached_at_[3] = {std::numeric_limits<double>::quiet_NaN(),
                                  std::numeric_limits<double>::quiet_NaN(),
                                  std::numeric_limits<double>::quiet_NaN()};
};

}  // namespace

double ArcCoverageDeg(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre) {
  if (points.size() < 2) return 0.0;
  std::vector<double> a;
  a.reserve(points.size());
  for (const auto& p : points) a.push_back(std::atan2(p.y() - centre.y(), p.x() - centre.x()));
  std::sort(a.begin(), a.end());
  double gap = a.front() + 2.0 * M_PI - a.back();
  for (size_t i = 1; i < a.size(); ++i) gap = std::max(gap, a[i] - a[i - 1]);
  return (2.0 * M_PI - gap) * 180.0 / M_PI;
}

CircleFitResult FitCircle(const std::vector<Eigen::Vector2d>& points,
                          const Eigen::Vector2d& initial_centre,
                          double initial_radius,
                          const CircleFitParams& params) {
  params.Check();
  CircleFitResult out;
  out.num_points = static_cast<int>(points.size());
  if (points.size() < 3) return out;
  double centre[2] = {initial_centre.x(), initial_centre.y()};
  double radius = initial_radius;
  ceres::Problem problem;
  problem.AddResidualBlock(
      new RobustRadialResiduals(points, params.loss_scale_m), nullptr, centre, &radius);
  // No bound on the radius: a bounded problem makes Ceres search along every step's projection
  // (one more evaluation of every residual per step); a radius that collapses is refused below
  // instead. Three unknowns: the normal equations are as exact as QR and cheaper.
  QuietSolverWarnings();
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = params.max_iterations;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  out.converged = summary.IsSolutionUsable() && std::isfinite(radius) && radius > 1e-4;
  out.centre = Eigen::Vector2d(centre[0], centre[1]);
  out.diameter_m = 2.0 * radius;
  std::vector<double> abs_res;
  abs_res.reserve(points.size());
  double ss = 0.0;
  for (const auto& p : points) {
    const double r = (p - out.centre).norm() - radius;
    ss += r * r;
    abs_res.push_back(std::abs(r));
  }
  out.rms_m = std::sqrt(ss / static_cast<double>(points.size()));
  out.robust_sigma_m = MadSigma(std::move(abs_res));
  out.arc_coverage_deg = ArcCoverageDeg(points, out.centre);
  if (out.converged) {
    // Covariance of (cx, cz, r) from the Cauchy-weighted Gauss-Newton normal matrix, scaled
    // by the measured residual spread (the model assumes unit-variance residuals).
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    const double s2 = params.loss_scale_m * params.loss_scale_m;
    for (const auto& p : points) {
      const Eigen::Vector2d d = p - out.centre;
      const double rho = d.norm();
      if (!(rho > 0.0)) continue;
      const double res = rho - radius;
      const Eigen::Vector3d j(-d.x() / rho, -d.y() / rho, -1.0);
      jtj += j * j.transpose() / (1.0 + res * res / s2);
    }
    Eigen::FullPivLU<Eigen::Matrix3d> lu(jtj);
    if (lu.isInvertible())
      out.diameter_sigma_m =
          2.0 * std::sqrt(std::max(0.0, lu.inverse()(2, 2))) * out.robust_sigma_m;
  }
  return out;
}

}  // namespace forsense3d
