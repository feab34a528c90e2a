#include "forsense3d/measure/volume.hpp"

#include <cmath>
#include <stdexcept>

#include "forsense3d/core/enum_names.hpp"

namespace forsense3d {

constexpr EnumName<VolumeFormula> kVolumeFormulaNames[] = {
    {VolumeFormula::kSmalian, "smalian"},
    {VolumeFormula::kHuber, "huber"},
    {VolumeFormula::kNewton, "newton"},
};

const char* ToString(VolumeFormula f) { return NameOf(kVolumeFormulaNames, f); }

VolumeFormula ParseVolumeFormula(const std::string& name) {
  return ValueOf(kVolumeFormulaNames, name, "volume formula");
}

void VolumeParams::Check() const {
  if (!(section_m > 0.0)) throw std::invalid_argument("VolumeParams: section_m must be > 0");
}

double SectionVolumeM3(VolumeFormula f, double d_base, double d_mid, double d_top, double length) {
  const auto area = [](double d) { return M_PI * d * d / 4.0; };
  switch (f) {
    case VolumeFormula::kSmalian:
      return length * (area(d_base) + area(d_top)) / 2.0;
    case VolumeFormula::kHuber:
      return length * area(d_mid);
    case VolumeFormula::kNewton:
      return length * (area(d_base) + 4.0 * area(d_mid) + area(d_top)) / 6.0;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double VolumeBetweenM3(const StemTaper& t, double from_m, double to_m, const VolumeParams& p) {
  p.Check();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (t.status != MeasureStatus::kOk || !(to_m >= from_m)) return kNaN;
  if (from_m < t.from_m() - 1e-9 || to_m > t.to_m() + 1e-9) return kNaN;
  const double length = to_m - from_m;
  if (length <= 0.0) return 0.0;
  const int n = std::max(1, static_cast<int>(std::ceil(length / p.section_m - 1e-9)));
  const double l = length / n;
  // Only the diameters the formula reads: Smalian's ends, Huber's middle, Newton's all three.
  const bool ends = p.formula != VolumeFormula::kHuber;
  const bool middle = p.formula != VolumeFormula::kSmalian;
  // A section's top is most often the next one's base to the bit: its diameter is read once.
  // The sections' heights ascend: each sample pair is searched from the last one's.
  double last_h = kNaN, last_d = kNaN;
  int hint = 0;
  auto diameter_at = [&](double h) {
    if (h != last_h) last_h = h, last_d = t.DiameterAt(h, &hint);
    return last_d;
  };
  double v = 0.0;
  for (int i = 0; i < n; ++i) {
    const double a = std::max(from_m + i * l, t.from_m());
    const double b = std::min(a + l, t.to_m());
    const double d_base = ends ? diameter_at(a) : kNaN;
    const double d_mid = middle ? t.DiameterAt((a + b) / 2.0, &hint) : kNaN;
    v += SectionVolumeM3(p.formula, d_base, d_mid, ends ? diameter_at(b) : kNaN, b - a);
  }
  return v;
}

StemVolume MeasureStemVolume(const StemTaper& t,
                             double straightness,
                             double span_from_m,
                             double span_to_m,
                             const VolumeParams& p) {
  StemVolume out;
  if (t.status != MeasureStatus::kOk) {
    out.status = t.status;
    return out;
  }
  out.from_m = t.from_m();
  out.to_m = t.to_m();
  out.gross_m3 = VolumeBetweenM3(t, out.from_m, out.to_m, p);
  // The span's ends may sit just inside the taper (the form allows it); clamp to it.
  constexpr double kTolerance = 0.1;
  if (t.from_m() <= span_from_m + kTolerance && t.to_m() >= span_to_m - kTolerance) {
    out.span_gross_m3 =
        VolumeBetweenM3(t, std::max(span_from_m, t.from_m()), std::min(span_to_m, t.to_m()), p);
    out.harvestable_m3 = out.span_gross_m3 * straightness;
  }
  out.status = MeasureStatus::kOk;
  return out;
}

}  // namespace forsense3d
