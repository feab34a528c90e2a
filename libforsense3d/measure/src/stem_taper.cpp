#include "forsense3d/measure/stem_taper.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "forsense3d/core/robust_stats.hpp"
#include "forsense3d/measure/stem_form.hpp"

namespace forsense3d {

void StemTaperParams::Check() const {
  if (!(max_gap_m >= 0.0)) throw std::invalid_argument("StemTaperParams: max_gap_m must be >= 0");
  if (!(diameter_half_window_m >= 0.0))
    throw std::invalid_argument("StemTaperParams: diameter_half_window_m must be >= 0");
  if (!(centre_half_window_m >= 0.0))
    throw std::invalid_argument("StemTaperParams: centre_half_window_m must be >= 0");
}

namespace {

/// Index i and weight t with height in [heights[i], heights[i+1]]; i = -1 outside.
std::pair<int, double> Bracket(const std::vector<double>& hs, double h) {
  if (hs.empty() || !(h >= hs.front() - 1e-9 && h <= hs.back() + 1e-9)) return {-1, 0.0};
  if (hs.size() == 1) return {0, 0.0};
  const auto it = std::upper_bound(hs.begin(), hs.end(), h);
  int i = static_cast<int>(it - hs.begin()) - 1;
  i = std::clamp(i, 0, static_cast<int>(hs.size()) - 2);
  const double t = std::clamp((h - hs[i]) / (hs[i + 1] - hs[i]), 0.0, 1.0);
  return {i, t};
}

/// Bracket's pair searched from `*hint` instead: the one i in [0, n - 2] with
/// (i == 0 or hs[i] <= h) and (i == n - 2 or h < hs[i + 1]), which is Bracket's (its upper
/// bound, less one, clamped), and the same t.
std::pair<int, double> BracketFrom(const std::vector<double>& hs, double h, int* hint) {
  if (hs.empty() || !(h >= hs.front() - 1e-9 && h <= hs.back() + 1e-9)) return {-1, 0.0};
  if (hs.size() == 1) return {0, 0.0};
  const int last = static_cast<int>(hs.size()) - 2;
  int i = std::clamp(*hint, 0, last);
  while (i > 0 && !(hs[i] <= h)) --i;
  while (i < last && !(h < hs[i + 1])) ++i;
  *hint = i;
  const double t = std::clamp((h - hs[i]) / (hs[i + 1] - hs[i]), 0.0, 1.0);
  return {i, t};
}

/// The samples' value at a bracket: NaN outside, the one sample's value for a single one.
template <typename T>
T Interpolate(const std::vector<T>& values, std::pair<int, double> bracket, const T& nan) {
  const auto [i, t] = bracket;
  if (i < 0) return nan;
  if (values.size() == 1) return values[0];
  return (1.0 - t) * values[static_cast<size_t>(i)] + t * values[static_cast<size_t>(i) + 1];
}

}  // namespace

double StemTaper::DiameterAt(double h) const {
  return Interpolate(diameters_m, Bracket(heights_m, h), kNaN);
}

Eigen::Vector3d StemTaper::CentreAt(double h) const {
  return Interpolate<Eigen::Vector3d>(
      centres_in_stem, Bracket(heights_m, h), Eigen::Vector3d::Constant(kNaN));
}

double StemTaper::DiameterAt(double h, int* hint) const {
  return Interpolate(diameters_m, BracketFrom(heights_m, h, hint), kNaN);
}

Eigen::Vector3d StemTaper::CentreAt(double h, int* hint) const {
  return Interpolate<Eigen::Vector3d>(
      centres_in_stem, BracketFrom(heights_m, h, hint), Eigen::Vector3d::Constant(kNaN));
}

StemTaper MakeStemTaper(const std::vector<double>& hs,
                        const std::vector<double>& ds,
                        const std::vector<Eigen::Vector3d>& cs) {
  if (hs.size() != ds.size() || hs.size() != cs.size())
    throw std::invalid_argument("MakeStemTaper: heights, diameters and centres differ in number");
  if (!std::is_sorted(hs.begin(), hs.end()))
    throw std::invalid_argument("MakeStemTaper: heights must ascend");
  StemTaper t;
  t.heights_m = hs;
  t.diameters_m = ds;
  t.centres_in_stem = cs;
  t.measured.assign(hs.size(), true);
  t.status = hs.size() >= 2 ? MeasureStatus::kOk : MeasureStatus::kTooFewPoints;
  return t;
}

StemTaper BuildStemTaper(const StemProfile& profile, const StemTaperParams& p) {
  p.Check();
  StemTaper out;
  const std::vector<ProfileSection>& ss = profile.sections;
  // The ok run from the first ok section up to the top or the first long gap.
  std::vector<size_t> ok;
  for (size_t i = 0; i < ss.size(); ++i) {
    if (ss[i].status != MeasureStatus::kOk) continue;
    if (!ok.empty() && ss[i].height_m - ss[ok.back()].height_m > p.max_gap_m + 1e-9) break;
    ok.push_back(i);
  }
  if (ok.size() < 2) {
    out.status = MeasureStatus::kTooFewPoints;
    return out;
  }
  std::vector<double> ok_h, ok_d;
  std::vector<Eigen::Vector3d> ok_c;
  for (size_t i : ok) {
    ok_h.push_back(ss[i].height_m);
    ok_c.push_back(ss[i].centre_in_stem);
    ok_d.push_back(ss[i].diameter_m);
  }
  const std::vector<Eigen::Vector3d> smooth = SmoothCentreLine(ok_h, ok_c, p.centre_half_window_m);
  // The window is kept symmetric (narrower near the ends), so that the median of a straight
  // taper is its value at the centre.
  std::vector<double> med_d(ok.size());
  for (size_t k = 0; k < ok.size(); ++k) {
    const double half =
        std::min({p.diameter_half_window_m, ok_h[k] - ok_h.front(), ok_h.back() - ok_h[k]});
    std::vector<double> near;
    for (size_t j = 0; j < ok.size(); ++j)
      if (std::abs(ok_h[j] - ok_h[k]) <= half + 1e-9) near.push_back(ok_d[j]);
    med_d[k] = MedianOfFinite(near);
  }
  const StemTaper ok_only = MakeStemTaper(ok_h, med_d, smooth);
  // Every section between the first and last ok one, gaps filled from the ok neighbours.
  for (size_t i = ok.front(); i <= ok.back(); ++i) {
    const double h = ss[i].height_m;
    out.heights_m.push_back(h);
    out.diameters_m.push_back(ok_only.DiameterAt(h));
    out.centres_in_stem.push_back(ok_only.CentreAt(h));
    const bool m = ss[i].status == MeasureStatus::kOk;
    out.measured.push_back(m);
  }
  const double step = out.heights_m[1] - out.heights_m[0];
  for (bool m : out.measured)
    if (!m) out.bridged_m += step;
  out.status = MeasureStatus::kOk;
  return out;
}

}  // namespace forsense3d
