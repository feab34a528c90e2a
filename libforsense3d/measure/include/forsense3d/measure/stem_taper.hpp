// The stem as volume and bucking see it: diameter and centre on a regular grid of heights
// along the axis, from a stem profile's ok sections, with short gaps bridged and marked.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "forsense3d/measure/status.hpp"
#include "forsense3d/measure/stem_profile.hpp"

namespace forsense3d {

struct StemTaperParams {
  /// A run of not-ok sections up to this long is bridged by straight lines in diameter and
  /// centre (marked measured = false); a longer gap ends the taper below it.
  double max_gap_m = 0.3;
  /// Each diameter is the median of the ok diameters within this half window: one bad
  /// section (a branch stub, a mixed edge) cannot make a bulge; a straight taper is unchanged
  /// (the window narrows symmetrically near the taper's ends).
  double diameter_half_window_m = 0.1;
  double centre_half_window_m = 0.25;  ///< SmoothCentreLine's window for the centres
  void Check() const;                  ///< throws std::invalid_argument naming the bad field
};

struct StemTaper {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk, or kTooFewPoints (under 2 samples)
  std::vector<double> heights_m;                  ///< ascending, the profile's step apart
  std::vector<double> diameters_m;                ///< over bark
  std::vector<Eigen::Vector3d> centres_in_stem;   ///< smoothed (stem frame, y along the axis)
  std::vector<bool> measured;                     ///< false where a gap was bridged
  double bridged_m = 0.0;  ///< the bridged samples' share of the length (a step each)

  double from_m() const { return heights_m.empty() ? kNaN : heights_m.front(); }
  double to_m() const { return heights_m.empty() ? kNaN : heights_m.back(); }
  /// Linear interpolation between the samples; NaN outside [from_m, to_m].
  double DiameterAt(double height_m) const;
  Eigen::Vector3d CentreAt(double height_m) const;
  /// The same values, the samples' pair searched from `*hint` (a sample index, 0 at first;
  /// left at the pair found): one or two steps for a height near the last one's, as a log's
  /// sections read them.
  double DiameterAt(double height_m, int* hint) const;
  Eigen::Vector3d CentreAt(double height_m, int* hint) const;

  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
};

/// The taper from the profile's first ok section up to its top (or the first gap longer than
/// params.max_gap_m): the samples of a taper never reach beyond what the frame saw.
StemTaper BuildStemTaper(const StemProfile& profile, const StemTaperParams& params = {});

/// A taper from given samples (heights ascending, all measured), as tests and a reader of
/// reference profiles build one.
StemTaper MakeStemTaper(const std::vector<double>& heights_m,
                        const std::vector<double>& diameters_m,
                        const std::vector<Eigen::Vector3d>& centres_in_stem);

}  // namespace forsense3d
