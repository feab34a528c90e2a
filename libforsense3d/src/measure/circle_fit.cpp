#include "forsense3d/measure/circle_fit.hpp"

#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/sized_cost_function.h>
#include <ceres/solver.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "forsense3d/core/robust_stats.hpp"

namespace forsense3d {

void CircleFitParams::Check() const {
  if (!(loss_scale_m > 0.0)) throw std::invalid_argument("CircleFitParams: loss_scale_m > 0");
  if (max_iterations < 1) throw std::invalid_argument("CircleFitParams: max_iterations >= 1");
}

namespace {

// r = |p - c| - R, with its exact derivatives (cheaper than automatic differentiation).
class RadialResidual final : public ceres::SizedCostFunction<1, 2, 1> {
 public:
  RadialResidual(double x, double z) : x_(x), z_(z) {}
  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const double dx = x_ - parameters[0][0], dz = z_ - parameters[0][1];
    const double rho = std::sqrt(dx * dx + dz * dz);
    residuals[0] = rho - parameters[1][0];
    if (jacobians) {
      const double inv = rho > 0.0 ? 1.0 / rho : 0.0;
      if (jacobians[0]) {
        jacobians[0][0] = -dx * inv;
        jacobians[0][1] = -dz * inv;
      }
      if (jacobians[1]) jacobians[1][0] = -1.0;
    }
    return true;
  }

 private:
  double x_, z_;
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
  // One loss shared by every residual (the problem does not own it), instead of one each.
  ceres::CauchyLoss loss(params.loss_scale_m);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (const auto& p : points) {
    problem.AddResidualBlock(new RadialResidual(p.x(), p.y()), &loss, centre, &radius);
  }
  problem.SetParameterLowerBound(&radius, 0, 1e-4);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = params.max_iterations;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  out.converged = summary.IsSolutionUsable() && std::isfinite(radius);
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
  out.robust_sigma_m = 1.4826 * UpperMedian(std::move(abs_res));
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
