// The stem's form from its profile's 3D centre line: straightness in 3D (1 - MD/DMD, the
// ForSense paper's Eq. 2 with the depth the 2D centre line cannot see), the maximum sagitta,
// sweep per metre, sinuosity and the direction of the sweep relative to the camera.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "forsense3d/measure/status.hpp"
#include "forsense3d/measure/stem_profile.hpp"

namespace forsense3d {

struct StemFormParams {
  double from_m = 0.3;  ///< the span the straight line joins (the ForSense paper's 0.3-2.7 m)
  double to_m = 2.7;
  /// The centre line is smoothed by a local quadratic fit over this half window along the
  /// axis, within the span (a 2 cm bow over 2.4 m loses under 0.5 mm of its sagitta to it).
  double smoothing_half_window_m = 0.25;
  double end_tolerance_m = 0.1;  ///< an end section may be this far inside the span
  double min_coverage = 0.6;     ///< share of the span's sections that must be ok
  /// Take the centres' noise out of MD (MeasureStemForm): MD^2 less the mean squared MD of the
  /// sections' noise alone (drawn from their standard errors, smoothed the same way).
  bool remove_noise = true;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

/// Which way the stem sweeps at its largest deviation, seen from the camera.
enum class SweepDirection { kTowards, kAway, kLeft, kRight };
const char* ToString(SweepDirection direction);  ///< "towards", "away", "left", "right"
/// One of those names; throws std::invalid_argument otherwise.
SweepDirection ParseSweepDirection(const std::string& name);

struct StemForm {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk, kHeightOutOfView (the frame does not
                                                  ///< see the span), kTooFewPoints
  double straightness = std::numeric_limits<double>::quiet_NaN();       ///< 1 - MD / DMD
  double max_sagitta_m = std::numeric_limits<double>::quiet_NaN();      ///< MD, in 3D, the noise
                                                                        ///< taken out
  double raw_max_sagitta_m = std::numeric_limits<double>::quiet_NaN();  ///< before that
  /// The noise taken out: sqrt(E[MD_noise^2]), the RMS MD of the centres' noise alone on a
  /// straight stem (0 when not removed or the errors are unknown).
  double md_noise_m = 0.0;
  double dmd_m = std::numeric_limits<double>::quiet_NaN();  ///< the diameter where MD occurs
  double md_height_m = std::numeric_limits<double>::quiet_NaN();
  double sweep_cm_per_m = std::numeric_limits<double>::quiet_NaN();  ///< MD over the span
  double sinuosity = std::numeric_limits<double>::quiet_NaN();  ///< centre line over chord length
  /// Direction of MD's offset from the straight line, degrees seen from above: 0 towards the
  /// camera, 90 to its right, 180 away, 270 to its left.
  double sweep_azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  SweepDirection sweep_direction = SweepDirection::kTowards;
  /// The chord of the span (its ends' smoothed centres) from the vertical, and the direction
  /// it leans to (azimuth as sweep_azimuth_deg); filled by MeasureFrame, which knows gravity.
  double lean_deg = std::numeric_limits<double>::quiet_NaN();
  double lean_azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> heights_m;                     ///< of the smoothed centre line's points
  std::vector<Eigen::Vector3d> centre_line_in_stem;  ///< smoothed, stem frame
  /// The point of centre_line_in_stem where MD occurs (-1 when not measured); the straight
  /// line joins the centre line's first and last points.
  int md_index = -1;
};

/// A direction's angle from the vertical, and where it leans seen from the camera: degrees
/// from above, 0 towards the camera, 90 to its right, 180 away, 270 to its left (NaN when
/// the direction is vertical).
struct Lean {
  double lean_deg = std::numeric_limits<double>::quiet_NaN();
  double azimuth_deg = std::numeric_limits<double>::quiet_NaN();
};
/// `up_in_camera` points up the stem; `down_in_camera` is gravity (camera frame: x right,
/// y down, z forward).
Lean LeanFromVertical(const Eigen::Vector3d& up_in_camera, const Eigen::Vector3d& down_in_camera);

/// The weights of the local quadratic fit at `height_m` (SmoothCentreLine) on each centre:
/// the smoothed centre is sum w_i c_i. Zero outside the window; the mean's where fewer than
/// five centres are in it.
std::vector<double> LocalQuadraticWeights(const std::vector<double>& heights_m,
                                          double height_m,
                                          double half_window_m);

/// Each centre replaced by a local quadratic fit (least squares of x, y and z against the
/// height) to the centres within `half_window_m` of its height: noise along the axis is
/// averaged while a bend longer than the window survives (a 2 cm bow over 2.4 m keeps all
/// but 0.5 mm of its sagitta with a 0.25 m half window). Heights ascending.
std::vector<Eigen::Vector3d> SmoothCentreLine(const std::vector<double>& heights_m,
                                              const std::vector<Eigen::Vector3d>& centres,
                                              double half_window_m);

/// The form of the profile's centre line between params.from_m and params.to_m: the ok
/// sections' centres smoothed (local quadratic fits along the axis), the straight line through
/// the smoothed centres at the span's ends, and the largest 3D distance from it.
StemForm MeasureStemForm(const StemProfile& profile, const StemFormParams& params = {});

}  // namespace forsense3d
