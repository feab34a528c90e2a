#include "forsense3d/measure/stem_form.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "forsense3d/core/azimuth.hpp"

namespace forsense3d {

void StemFormParams::Check() const {
  if (!(to_m > from_m && from_m >= 0.0))
    throw std::invalid_argument("StemFormParams: need 0 <= from_m < to_m");
  if (!(smoothing_half_window_m >= 0.0))
    throw std::invalid_argument("StemFormParams: smoothing_half_window_m must be >= 0");
  if (!(end_tolerance_m >= 0.0))
    throw std::invalid_argument("StemFormParams: end_tolerance_m must be >= 0");
  if (!(min_coverage >= 0.0 && min_coverage <= 1.0))
    throw std::invalid_argument("StemFormParams: min_coverage must be in [0, 1]");
}

const char* ToString(SweepDirection d) {
  switch (d) {
    case SweepDirection::kTowards:
      return "towards";
    case SweepDirection::kAway:
      return "away";
    case SweepDirection::kLeft:
      return "left";
    case SweepDirection::kRight:
      return "right";
  }
  return "towards";
}

SweepDirection ParseSweepDirection(const std::string& name) {
  for (SweepDirection d : {SweepDirection::kTowards,
                           SweepDirection::kAway,
                           SweepDirection::kLeft,
                           SweepDirection::kRight})
    if (name == ToString(d)) return d;
  throw std::invalid_argument("unknown sweep direction \"" + name + "\"");
}

Lean LeanFromVertical(const Eigen::Vector3d& up_in_camera, const Eigen::Vector3d& down_in_camera) {
  Lean out;
  const Eigen::Vector3d u = -down_in_camera.normalized();
  const Eigen::Vector3d d = up_in_camera.normalized();
  out.lean_deg = std::acos(std::clamp(d.dot(u), -1.0, 1.0)) * 180.0 / M_PI;
  out.azimuth_deg = AzimuthSeenFromCamera(d, down_in_camera);
  return out;
}

namespace {

/// The centre at height h of a local quadratic fit (least squares, each of x, y, z against the
/// height) to the centres within `half_window` of h; the mean where too few points are near.
Eigen::Vector3d LocalQuadratic(const std::vector<double>& hs,
                               const std::vector<Eigen::Vector3d>& cs,
                               double h,
                               double half_window) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d atc = Eigen::Matrix3d::Zero();  // rows: 1, d, d^2; columns: x, y, z
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = 0; i < hs.size(); ++i) {
    const double d = hs[i] - h;
    if (std::abs(d) > half_window + 1e-9) continue;
    const Eigen::Vector3d basis(1.0, d, d * d);
    ata += basis * basis.transpose();
    atc += basis * cs[i].transpose();
    sum += cs[i];
    ++n;
  }
  if (n == 0) return Eigen::Vector3d::Zero();
  if (n < 5) return sum / n;
  const Eigen::Matrix3d coef = ata.ldlt().solve(atc);
  return coef.row(0).transpose();  // the fit at d = 0
}

}  // namespace

std::vector<double> LocalQuadraticWeights(const std::vector<double>& hs,
                                          double h,
                                          double half_window) {
  std::vector<double> w(hs.size(), 0.0);
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  int n = 0;
  for (size_t i = 0; i < hs.size(); ++i) {
    const double d = hs[i] - h;
    if (std::abs(d) > half_window + 1e-9) continue;
    const Eigen::Vector3d basis(1.0, d, d * d);
    ata += basis * basis.transpose();
    ++n;
  }
  if (n == 0) return w;
  // The fit at d = 0 is e0^T (A^T A)^-1 A^T c: weight e0^T (A^T A)^-1 basis_i (the mean's 1 / n
  // with fewer than five).
  const Eigen::Vector3d row = n < 5 ? Eigen::Vector3d::Zero()
                                    : Eigen::Vector3d(ata.ldlt().solve(Eigen::Vector3d::UnitX()));
  for (size_t i = 0; i < hs.size(); ++i) {
    const double d = hs[i] - h;
    if (std::abs(d) > half_window + 1e-9) continue;
    w[i] = n < 5 ? 1.0 / n : row.dot(Eigen::Vector3d(1.0, d, d * d));
  }
  return w;
}

std::vector<Eigen::Vector3d> SmoothCentreLine(const std::vector<double>& hs,
                                              const std::vector<Eigen::Vector3d>& cs,
                                              double half_window_m) {
  if (hs.size() != cs.size())
    throw std::invalid_argument("SmoothCentreLine: heights and centres differ in number");
  std::vector<Eigen::Vector3d> out;
  out.reserve(hs.size());
  for (double h : hs) out.push_back(LocalQuadratic(hs, cs, h, half_window_m));
  return out;
}

StemForm MeasureStemForm(const StemProfile& profile, const StemFormParams& p) {
  p.Check();
  StemForm out;
  // The ok sections inside the span; the smoothing stays inside it (the centre line may bend
  // at its ends).
  std::vector<double> hs, ds, var;  // var: the centre's noise variance across the axis
  std::vector<Eigen::Vector3d> cs;
  int in_span = 0;
  for (const ProfileSection& s : profile.sections) {
    if (s.height_m < p.from_m - 1e-9 || s.height_m > p.to_m + 1e-9) continue;
    ++in_span;
    if (s.status != MeasureStatus::kOk) continue;
    hs.push_back(s.height_m);
    cs.push_back(s.centre_in_stem);
    ds.push_back(s.diameter_m);
    var.push_back(s.centre_se_across_m * s.centre_se_across_m +
                  s.centre_se_towards_m * s.centre_se_towards_m);
  }
  if (hs.empty() || hs.front() > p.from_m + p.end_tolerance_m ||
      hs.back() < p.to_m - p.end_tolerance_m) {
    out.status = MeasureStatus::kHeightOutOfView;
    return out;
  }
  if (hs.size() < 3 || hs.size() < p.min_coverage * in_span) {
    out.status = MeasureStatus::kTooFewPoints;
    return out;
  }
  out.heights_m = hs;
  out.centre_line_in_stem = SmoothCentreLine(hs, cs, p.smoothing_half_window_m);
  // Eq. (2) of the ForSense paper in 3D: the largest distance from the line joining the ends.
  const Eigen::Vector3d a = out.centre_line_in_stem.front(), b = out.centre_line_in_stem.back();
  const Eigen::Vector3d dir = (b - a).normalized();
  const double chord = (b - a).norm();
  // The centres' noise inflates every offset (and the largest of many most): each offset's
  // noise variance s^2 is its smoothed centre's, sum w_i^2 var_i over the local quadratic's
  // weights, plus the ends' ((1 - t)^2 s_a^2 + t^2 s_b^2 at the fraction t along the chord).
  // The largest squared noise of N independent stretches (the span over the smoothing window)
  // is about s^2 ln N for a two-dimensional Gaussian, so the offsets compared are
  // sqrt(max(0, |o|^2 - L s^2)) with L = max(1, ln N).
  std::vector<double> noise_var(hs.size(), 0.0);
  std::vector<double> finite;
  for (double v : var)
    if (std::isfinite(v)) finite.push_back(v);
  const bool remove = p.remove_noise && !finite.empty();
  if (remove) {
    std::nth_element(finite.begin(), finite.begin() + static_cast<std::ptrdiff_t>(finite.size() / 2),
                     finite.end());
    const double typical = finite[finite.size() / 2];
    for (double& v : var)
      if (!std::isfinite(v)) v = typical;
    for (size_t k = 0; k < hs.size(); ++k) {
      const std::vector<double> w = LocalQuadraticWeights(hs, hs[k], p.smoothing_half_window_m);
      for (size_t i = 0; i < w.size(); ++i) noise_var[k] += w[i] * w[i] * var[i];
    }
  }
  const double independent =
      (hs.back() - hs.front()) / std::max(1e-3, 2.0 * p.smoothing_half_window_m);
  const double extreme = std::max(1.0, std::log(std::max(1.0, independent)));
  double length = 0.0;
  size_t worst = 0;
  Eigen::Vector3d worst_offset = Eigen::Vector3d::Zero();
  double worst_noise = 0.0;
  out.max_sagitta_m = -1.0;
  out.raw_max_sagitta_m = 0.0;
  for (size_t k = 0; k < out.centre_line_in_stem.size(); ++k) {
    const Eigen::Vector3d& c = out.centre_line_in_stem[k];
    if (k > 0) length += (c - out.centre_line_in_stem[k - 1]).norm();
    const Eigen::Vector3d off = (c - a) - (c - a).dot(dir) * dir;
    out.raw_max_sagitta_m = std::max(out.raw_max_sagitta_m, off.norm());
    const double t = chord > 0.0 ? std::clamp((c - a).dot(dir) / chord, 0.0, 1.0) : 0.0;
    const double s2 = remove ? noise_var[k] + (1.0 - t) * (1.0 - t) * noise_var.front() +
                                   t * t * noise_var.back()
                             : 0.0;
    const double sagitta = std::sqrt(std::max(0.0, off.squaredNorm() - extreme * s2));
    if (sagitta > out.max_sagitta_m) {
      out.max_sagitta_m = sagitta;
      worst = k;
      worst_offset = off;
      worst_noise = std::sqrt(extreme * s2);
    }
  }
  out.md_noise_m = worst_noise;
  out.md_index = static_cast<int>(worst);
  out.md_height_m = out.heights_m[worst];
  out.dmd_m = ds[worst];
  out.straightness = 1.0 - out.max_sagitta_m / out.dmd_m;
  out.sweep_cm_per_m = 100.0 * out.max_sagitta_m / chord;
  out.sinuosity = length / chord;
  // Seen from above: towards the camera is -z, its right is -x (x = y x z, y up).
  const double az = std::atan2(-worst_offset.x(), -worst_offset.z()) * 180.0 / M_PI;
  out.sweep_azimuth_deg = az < 0.0 ? az + 360.0 : az;
  const double q = out.sweep_azimuth_deg;
  out.sweep_direction = q < 45.0 || q >= 315.0 ? SweepDirection::kTowards
                        : q < 135.0            ? SweepDirection::kRight
                        : q < 225.0            ? SweepDirection::kAway
                                               : SweepDirection::kLeft;
  out.status = MeasureStatus::kOk;
  return out;
}

}  // namespace forsense3d
