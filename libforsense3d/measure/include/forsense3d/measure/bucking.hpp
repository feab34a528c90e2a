// Optimal bucking: cutting the measured stem into logs of given products so that their total
// value is greatest, by dynamic programming over candidate cut heights. The ForSense paper's
// recursive split of a crooked stem into straighter logs (its Fig. 11, valued by its Eq. 3,
// V_H = V_G x straightness) is the product set {one product, any length, value per m^3 = 1,
// straightness_weighted}: the plan then maximises the sum of the logs' harvestable volumes.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "forsense3d/measure/status.hpp"
#include "forsense3d/measure/stem_taper.hpp"
#include "forsense3d/measure/volume.hpp"

namespace forsense3d {

/// One log product: the lengths it may have, what its small end and its sweep must meet, and
/// its value.
struct LogProduct {
  std::string name = "sawlog";
  double min_length_m = 2.4;  ///< nominal length, without the trim allowance
  double max_length_m = 2.4;
  double length_step_m = 0.3;               ///< lengths min, min + step, ... up to max
  double min_small_end_diameter_cm = 15.0;  ///< under bark
  double max_sweep_cm_per_m = 1.0;          ///< the log's sagitta over its length
  double value_per_m3 = 100.0;              ///< of the log's gross volume over its nominal length
  double bark_deduction_cm = 1.0;           ///< double bark thickness taken off the small end
  /// Value x the log's straightness (1 - MD/DMD over the log): Eq. 3 of the ForSense paper.
  bool straightness_weighted = false;
  void Check() const;  ///< throws std::invalid_argument naming the product and the field
};

struct BuckingParams {
  std::vector<LogProduct> products = DefaultProducts();
  double kerf_m = 0.005;  ///< saw cut, lost at the top of every log
  double trim_m = 0.1;    ///< allowance cut with each log beyond its nominal length
  /// Candidate cuts lie on this grid from the taper's base; a log with its trim and kerf takes
  /// the whole grid steps it needs.
  double grid_m = 0.05;
  VolumeParams volume;
  void Check() const;  ///< throws std::invalid_argument naming the bad field

  /// A 2.4 m sawlog (the ForSense paper's log), a 1.2-2.1 m short sawlog and 1.2-3.6 m pulpwood;
  /// values are relative.
  static std::vector<LogProduct> DefaultProducts();
};

struct BuckedLog {
  int product = -1;  ///< index into BuckingParams::products
  std::string product_name;
  double from_m = 0.0;                 ///< the log's butt (along the axis from the ground)
  double to_m = 0.0;                   ///< its nominal top
  double cut_m = 0.0;                  ///< where it is cut: to_m + trim
  double length_m = 0.0;               ///< nominal
  double small_end_diameter_cm = 0.0;  ///< under bark
  double volume_m3 = 0.0;              ///< gross, over the nominal length
  double sweep_cm_per_m = 0.0;
  double straightness = 0.0;
  double value = 0.0;
};

struct BuckingPlan {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk, or the taper's status
  std::vector<BuckedLog> logs;                    ///< from the base up
  double total_value = 0.0;
  double total_volume_m3 = 0.0;
  double from_m = std::numeric_limits<double>::quiet_NaN();  ///< the taper bucked
  double to_m = std::numeric_limits<double>::quiet_NaN();
};

/// The log of product p with nominal length `length_m` whose butt is at `from_m`, measured on
/// the taper; its value is 0 when it misses the product's small end or sweep (or leaves the
/// taper), with volume and sweep still filled where the taper covers it.
BuckedLog MeasureLog(const StemTaper& taper,
                     const BuckingParams& params,
                     int product,
                     double from_m,
                     double length_m);

/// The plan of greatest total value over the taper (dynamic programming over the grid: best
/// from a cut = the better of wasting one grid step and every log that may start there plus
/// the best from its top).
BuckingPlan OptimiseBucking(const StemTaper& taper, const BuckingParams& params = {});

/// The common manual rule to compare with: logs of one fixed length cut one after another
/// from the base, each given the most valuable product that has logs of that length and that it
/// meets (none: waste). It is one of the plans OptimiseBucking weighs, so never worth more.
BuckingPlan BuckFixedLengths(const StemTaper& taper,
                             double length_m = 2.4,
                             const BuckingParams& params = {});

}  // namespace forsense3d
