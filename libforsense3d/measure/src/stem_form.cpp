#include "forsense3d/measure/stem_form.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "forsense3d/core/azimuth.hpp"
#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/core/random.hpp"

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

constexpr EnumName<SweepDirection> kSweepDirectionNames[] = {
    {SweepDirection::kTowards, "towards"},
    {SweepDirection::kAway, "away"},
    {SweepDirection::kLeft, "left"},
    {SweepDirection::kRight, "right"},
};

const char* ToString(SweepDirection d) { return NameOf(kSweepDirectionNames, d); }

SweepDirection ParseSweepDirection(const std::string& name) {
  return ValueOf(kSweepDirectionNames, name, "sweep direction");
}

Lean LeanFromVertical(const Eigen::Vector3d& up_in_camera, const Eigen::Vector3d& down_in_camera) {
  Lean out;
  const Eigen::Vector3d u = -down_in_camera.normalized();
  const Eigen::Vector3d d = up_in_camera.normalized();
  out.lean_deg = std::acos(std::clamp(d.dot(u), -1.0, 1.0)) * 180.0 / M_PI;
  out.azimuth_deg = AzimuthSeenFromCamera(d, down_in_camera);
  return out;
}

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
  const Eigen::Vector3d row =
      n < 5 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(ata.ldlt().solve(Eigen::Vector3d::UnitX()));
  for (size_t i = 0; i < hs.size(); ++i) {
    const double d = hs[i] - h;
    if (std::abs(d) > half_window + 1e-9) continue;
    w[i] = n < 5 ? 1.0 / n : row.dot(Eigen::Vector3d(1.0, d, d * d));
  }
  return w;
}

namespace {

/// Each point's local-quadratic weights on every centre (LocalQuadraticWeights), one row a
/// point, with the range of its non-zero weights (the centres within the window).
struct SmoothingWeights {
  std::vector<std::vector<double>> rows;
  std::vector<size_t> first, end;  ///< per row: the weights outside [first, end) are 0
  size_t size() const { return rows.size(); }
};
SmoothingWeights WeightsAt(const std::vector<double>& hs, double half_window_m) {
  SmoothingWeights w;
  w.rows.reserve(hs.size());
  for (double h : hs) {
    w.rows.push_back(LocalQuadraticWeights(hs, h, half_window_m));
    const std::vector<double>& row = w.rows.back();
    size_t a = 0, b = row.size();
    while (a < b && row[a] == 0.0) ++a;
    while (b > a && row[b - 1] == 0.0) --b;
    w.first.push_back(a);
    w.end.push_back(b);
  }
  return w;
}

/// The weighted sums: each row's smoothed value. The zero weights are left out: adding 0 times
/// a finite value leaves the sum as it is.
std::vector<Eigen::Vector3d> Smooth(const SmoothingWeights& w,
                                    const std::vector<Eigen::Vector3d>& values) {
  std::vector<Eigen::Vector3d> out(w.size(), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < w.size(); ++k)
    for (size_t i = w.first[k]; i < std::min(w.end[k], values.size()); ++i)
      out[k] += w.rows[k][i] * values[i];
  return out;
}

}  // namespace

std::vector<Eigen::Vector3d> SmoothCentreLine(const std::vector<double>& hs,
                                              const std::vector<Eigen::Vector3d>& cs,
                                              double half_window_m) {
  if (hs.size() != cs.size())
    throw std::invalid_argument("SmoothCentreLine: heights and centres differ in number");
  // Each centre: the local quadratic fit at its height (the mean where fewer than five
  // centres are near), as the weighted sum of the centres.
  return Smooth(WeightsAt(hs, half_window_m), cs);
}

namespace {

/// NaN entries replaced by the median of the finite ones (0 when none is finite).
void FillUnknownWithMedian(std::vector<double>* v) {
  std::vector<double> finite;
  for (double x : *v)
    if (std::isfinite(x)) finite.push_back(x);
  double fill = 0.0;
  if (!finite.empty()) {
    std::nth_element(finite.begin(),
                     finite.begin() + static_cast<std::ptrdiff_t>(finite.size() / 2),
                     finite.end());
    fill = finite[finite.size() / 2];
  }
  for (double& x : *v)
    if (!std::isfinite(x)) x = fill;
}

/// The standard normal draws of NoiseOnlyMdSquared for n centres: 2 n per draw, from the
/// generator seeded by n, in its order. They depend on n alone, and a walk-by's frames have a
/// few values of n between them (at most 49 centres in the default 0.3-2.7 m span, one every
/// 5 cm), so each thread keeps those it made for up to kMaxCachedCentres centres: at most
/// 4.8 MB, were every n up to it met.
constexpr size_t kMaxCachedCentres = 96;
const std::vector<double>& StandardNormalDraws(size_t n, int draws) {
  thread_local std::vector<std::vector<double>> cached(kMaxCachedCentres + 1);
  thread_local std::vector<double> uncached;
  std::vector<double>& out = n <= kMaxCachedCentres ? cached[n] : uncached;
  const size_t size = 2 * n * static_cast<size_t>(draws);
  if (out.size() == size && n <= kMaxCachedCentres) return out;
  out.resize(size);
  Random rng(0x5eed5a9u + n);
  for (double& z : out) z = rng.Normal();
  return out;
}

/// E[MD^2] of the centres' noise alone (MeasureStemForm): 64 seeded draws.
double NoiseOnlyMdSquared(const SmoothingWeights& w,
                          const std::vector<double>& se_x,
                          const std::vector<double>& se_z,
                          const std::vector<double>& ts,
                          const Eigen::Vector3d& dir) {
  const size_t n = w.size();
  bool any = false;
  for (size_t i = 0; i < n; ++i) any |= se_x[i] > 0.0 || se_z[i] > 0.0;
  if (!any || n < 2) return 0.0;
  constexpr int kDraws = 64;
  const std::vector<double>& draws = StandardNormalDraws(n, kDraws);
  std::vector<Eigen::Vector3d> noise(n);
  double sum = 0.0;
  for (int d = 0; d < kDraws; ++d) {
    // Each centre's pair of draws: the first for z (towards the camera), the second for x.
    const double* const z = &draws[static_cast<size_t>(d) * 2 * n];
    for (size_t i = 0; i < n; ++i)
      noise[i] = Eigen::Vector3d(se_x[i] * z[2 * i + 1], 0.0, se_z[i] * z[2 * i]);
    const std::vector<Eigen::Vector3d> smooth = Smooth(w, noise);
    double md2 = 0.0;
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d e = smooth[k] - (1.0 - ts[k]) * smooth.front() - ts[k] * smooth.back();
      md2 = std::max(md2, (e - e.dot(dir) * dir).squaredNorm());
    }
    sum += md2;
  }
  return sum / kDraws;
}

}  // namespace

StemForm MeasureStemForm(const StemProfile& profile, const StemFormParams& p) {
  p.Check();
  StemForm out;
  // The ok sections inside the span; the smoothing stays inside it (the centre line may bend
  // at its ends).
  std::vector<double> hs, ds, var_x, var_z;  // the centres' noise variances (x, z)
  std::vector<Eigen::Vector3d> cs;
  int in_span = 0;
  for (const ProfileSection& s : profile.sections) {
    if (s.height_m < p.from_m - 1e-9 || s.height_m > p.to_m + 1e-9) continue;
    ++in_span;
    if (s.status != MeasureStatus::kOk) continue;
    hs.push_back(s.height_m);
    cs.push_back(s.centre_in_stem);
    ds.push_back(s.diameter_m);
    var_x.push_back(s.centre_se_across_m * s.centre_se_across_m);
    var_z.push_back(s.centre_se_towards_m * s.centre_se_towards_m);
  }
  if (hs.empty() || hs.front() > p.from_m + p.end_tolerance_m ||
      hs.back() < p.to_m - p.end_tolerance_m) {
    out.status = MeasureStatus::kHeightOutOfView;
    return out;
  }
  if (hs.size() < 3 || static_cast<double>(hs.size()) < p.min_coverage * in_span) {
    out.status = MeasureStatus::kTooFewPoints;
    return out;
  }
  out.heights_m = hs;
  const SmoothingWeights weights = WeightsAt(hs, p.smoothing_half_window_m);
  out.centre_line_in_stem = Smooth(weights, cs);
  // Eq. (2) of the ForSense paper in 3D: the largest distance from the line joining the ends.
  const Eigen::Vector3d a = out.centre_line_in_stem.front(), b = out.centre_line_in_stem.back();
  const Eigen::Vector3d dir = (b - a).normalized();
  const double chord = (b - a).norm();
  FillUnknownWithMedian(&var_x);
  FillUnknownWithMedian(&var_z);
  double length = 0.0;
  size_t worst = 0;
  Eigen::Vector3d worst_offset = Eigen::Vector3d::Zero();
  double raw = -1.0;
  std::vector<double> ts(hs.size(), 0.0);  // each point's fraction along the chord
  for (size_t k = 0; k < out.centre_line_in_stem.size(); ++k) {
    const Eigen::Vector3d& c = out.centre_line_in_stem[k];
    if (k > 0) length += (c - out.centre_line_in_stem[k - 1]).norm();
    ts[k] = chord > 0.0 ? std::clamp((c - a).dot(dir) / chord, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d off = (c - a) - (c - a).dot(dir) * dir;
    if (off.norm() > raw) {
      raw = off.norm();
      worst = k;
      worst_offset = off;
    }
  }
  out.raw_max_sagitta_m = raw;
  // The centres' noise makes every offset larger on average and the largest of them larger
  // still. Its share of MD^2 is E[MD_noise^2], the squared MD of the centres' noise alone on a
  // straight stem: each section's centre drawn from its standard errors (across the view,
  // along the line of sight), smoothed with the same weights, its offsets from the line
  // through its smoothed ends taken to first order (P_perp(n_k - (1 - t_k) n_a - t_k n_b)),
  // over 64 seeded draws. MD = sqrt(max(0, MD_raw^2 - E[MD_noise^2])).
  out.max_sagitta_m = raw;
  if (p.remove_noise) {
    std::vector<double> se_x, se_z;
    for (size_t i = 0; i < hs.size(); ++i) {
      se_x.push_back(std::sqrt(std::max(0.0, var_x[i])));
      se_z.push_back(std::sqrt(std::max(0.0, var_z[i])));
    }
    const double noise2 = NoiseOnlyMdSquared(weights, se_x, se_z, ts, dir);
    out.md_noise_m = std::sqrt(noise2);
    out.max_sagitta_m = std::sqrt(std::max(0.0, raw * raw - noise2));
  }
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
