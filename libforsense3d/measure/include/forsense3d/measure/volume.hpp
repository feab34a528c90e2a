// Stem volume from a taper: the classical log formulas over short sections, and the ForSense
// paper's harvestable volume (its Eq. 3, V_H = V_G x straightness).
#pragma once

#include <limits>
#include <string>

#include "forsense3d/measure/status.hpp"
#include "forsense3d/measure/stem_taper.hpp"

namespace forsense3d {

/// The section formulas, with A = pi d^2 / 4 and L the section's length:
///  Smalian V = L (A_base + A_top) / 2, Huber V = L A_middle,
///  Newton  V = L (A_base + 4 A_middle + A_top) / 6.
/// Newton is exact for a cone, a paraboloid and a neiloid; on a single long section Smalian
/// over-estimates a neiloid (butt swell) and Huber under-estimates it (docs/volume.md).
enum class VolumeFormula { kSmalian, kHuber, kNewton };
const char* ToString(VolumeFormula formula);  ///< "smalian", "huber", "newton"
/// One of those names; throws std::invalid_argument naming the choices otherwise.
VolumeFormula ParseVolumeFormula(const std::string& name);

/// The volume of one section of length `length_m` from its diameters at the base, middle and
/// top (m^3).
double SectionVolumeM3(VolumeFormula formula,
                       double base_diameter_m,
                       double middle_diameter_m,
                       double top_diameter_m,
                       double length_m);

struct VolumeParams {
  VolumeFormula formula = VolumeFormula::kSmalian;
  /// Sections of at most this length (equal lengths between the ends); with the profile's
  /// 5 cm step, 0.1 m puts Huber's and Newton's middle diameter on a measured section.
  double section_m = 0.1;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

/// The volume of the stem between two heights (inside the taper), summed over sections;
/// NaN when the span leaves the taper.
double VolumeBetweenM3(const StemTaper& taper,
                       double from_m,
                       double to_m,
                       const VolumeParams& params = {});

struct StemVolume {
  MeasureStatus status = MeasureStatus::kNotRun;               ///< kOk, or the taper's status
  double gross_m3 = std::numeric_limits<double>::quiet_NaN();  ///< V_G over the whole taper
  double from_m = std::numeric_limits<double>::quiet_NaN();    ///< the taper's span
  double to_m = std::numeric_limits<double>::quiet_NaN();
  /// V_G between the form's span (0.3-2.7 m), and V_H = that x straightness (Eq. 3 of the
  /// ForSense paper); NaN when the taper does not cover the span or straightness is NaN.
  double span_gross_m3 = std::numeric_limits<double>::quiet_NaN();
  double harvestable_m3 = std::numeric_limits<double>::quiet_NaN();
};

/// Gross volume over the taper and the harvestable volume over [span_from_m, span_to_m].
StemVolume MeasureStemVolume(const StemTaper& taper,
                             double straightness,
                             double span_from_m = 0.3,
                             double span_to_m = 2.7,
                             const VolumeParams& params = {});

}  // namespace forsense3d
