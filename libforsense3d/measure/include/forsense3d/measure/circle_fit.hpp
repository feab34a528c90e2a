// Robust least-squares circle through 2D arc points (Ceres), the cross-check of chord + LUT.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace forsense3d {

struct CircleFitParams {
  double loss_scale_m = 0.005;  ///< Cauchy loss scale on the radial residual
  int max_iterations = 50;
  void Check() const;
};

struct CircleFitResult {
  bool converged = false;
  double diameter_m = 0.0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< in the points' frame
  double rms_m = 0.0;                                ///< RMS radial residual over all points
  double robust_sigma_m = 0.0;                       ///< 1.4826 x median |radial residual|
  double diameter_sigma_m = 0.0;  ///< standard error of the diameter (Ceres covariance)
  /// Covariance of (centre x, centre z, radius), m^2: the Cauchy-weighted Gauss-Newton normal
  /// matrix inverted and scaled by robust_sigma_m^2; zero when that matrix is singular.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double arc_coverage_deg = 0.0;  ///< angle the points span around the centre
  int num_points = 0;
};

/// Minimises sum rho(|p_i - c| - r) with a Cauchy rho, from the given start.
CircleFitResult FitCircle(const std::vector<Eigen::Vector2d>& points,
                          const Eigen::Vector2d& initial_centre,
                          double initial_radius_m,
                          const CircleFitParams& params = {});

/// The angular span (degrees) of `points` seen from `centre`: 360 minus the largest gap.
double ArcCoverageDeg(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre);

}  // namespace forsense3d
