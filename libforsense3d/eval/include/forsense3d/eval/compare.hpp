// Accuracy of measurements against truth.json: each frame and tree row matched to its truth,
// then per method, quantity and height, overall and per distance, tilt and camera bin, at frame
// and tree level, plus the repeatability of the per-frame values within each tree
// (`forsense3d compare`; its files and tables: eval/compare_report.hpp).
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "forsense3d/eval/error_stats.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/results/results.hpp"

namespace forsense3d {

/// One measured capture with its truth.
struct CaptureForComparison {
  std::string name;  ///< how the capture is named in the outputs (its path)
  Capture capture;   ///< for the gravity of each frame and the image size
  CaptureTruth truth;
  CaptureMeasurement measurement;
};

/// Frame-level or tree-level values.
enum class Level { kFrame, kTree };
const char* ToString(Level level);  ///< "frame", "tree"

/// How the accuracy rows group values.
enum class BinGroup { kAll, kDistance, kTilt, kCamera, kSweep };
inline constexpr BinGroup kBinGroups[5] = {
    BinGroup::kAll, BinGroup::kDistance, BinGroup::kTilt, BinGroup::kCamera, BinGroup::kSweep};
const char* ToString(BinGroup group);  ///< "all", "distance", "tilt", "camera", "sweep"

/// One estimate and its truth. The estimate is NaN when the method gave none (a frame that
/// is not ok, a height out of view): such values count in n_expected but not in the errors.
struct MatchedValue {
  std::string capture;
  std::string frame;  ///< empty for tree-level values
  Method method = Method::k3d;
  Quantity quantity = Quantity::kDbh;
  TreeId tree_id;  ///< the truth tree matched
  double estimate = 0.0, truth = 0.0;
  double distance_m = 0.0;        ///< camera to the stem axis (truth.json); NaN when unknown
  double tilt_deg = 0.0;          ///< CameraTiltDeg of the frame's gravity; NaN when unknown
  double camera_height_m = 0.0;   ///< from truth.json; NaN when unknown
  std::string camera;             ///< depth image size "WxH"
  double truth_sagitta_cm = 0.0;  ///< the tree's true maximum sagitta; NaN when unknown
  /// For a diameter: what a girth tape reads at its height (truth.json's tape_*); NaN when
  /// the truth does not give it.
  double truth_tape_cm = std::numeric_limits<double>::quiet_NaN();
  double sweep_azimuth_deg = 0.0;  ///< where it points seen from the camera (truth.json)
  /// The lowest and highest height of the tree's pixels in the frame (truth.json); NaN when
  /// unknown. SeesSpan: the frame shows the stem from `from_m` to `to_m`.
  std::array<double, 2> stem_span_m = {0.0, 0.0};
  bool SeesSpan(double from_m, double to_m) const {
    return stem_span_m[0] <= from_m && stem_span_m[1] >= to_m;
  }
  /// The bin of this value in `group` ("all", DistanceBin, TiltBin, the camera or SweepBin).
  std::string Bin(BinGroup group) const;
};

struct AccuracyRow {
  Level level = Level::kFrame;
  Method method = Method::k3d;
  Quantity quantity = Quantity::kDbh;
  BinGroup group = BinGroup::kAll;
  std::string bin;     ///< "all", "1-2 m", "10-15 deg", "848x480", ...
  int n_expected = 0;  ///< values with a truth
  ErrorStats stats;    ///< over those with an estimate too
};

/// Spread of the per-frame values within each tree (after the 1.5 IQR rule), over the trees
/// with at least two such values.
struct RepeatabilityRow {
  Method method = Method::k3d;
  Quantity quantity = Quantity::kDbh;
  int n_trees = 0;
  double mean_sd = 0, median_sd = 0, max_sd = 0;  ///< standard deviation within a tree
  double mean_pair_difference = 0;  ///< mean over trees of the mean |x_i - x_j| over pairs of
                                    ///< one tree's frames
};

/// The bucking plans' value over the point-cloud frames that have one: the optimal plan
/// against fixed-length logs from the base, on the same measured profiles.
struct BuckingSummary {
  int frames = 0;
  double optimal_value = 0.0, fixed_value = 0.0;
  int frames_gaining = 0;  ///< where the optimal plan is worth more
  /// The same over the frames where the fixed rule cuts at least one log (the others see
  /// less stem than one fixed log takes).
  int frames_with_fixed_log = 0;
  double optimal_value_there = 0.0, fixed_value_there = 0.0;
};

struct Comparison {
  std::vector<MatchedValue> frame_values, tree_values;
  BuckingSummary bucking;
  std::vector<AccuracyRow> accuracy;
  std::vector<RepeatabilityRow> repeatability;
  /// The accuracy row of (level, method, quantity, group, bin); null when there is none.
  const AccuracyRow* Find(
      Level level, Method method, Quantity quantity, BinGroup group, const std::string& bin) const;
};

/// Matches every frame row and tree row to the truth (a frame to the tree with the most stem
/// pixels in it; a capture's tree row to the tree with the most stem pixels over all frames,
/// else the first tree) and computes the tables.
Comparison CompareWithTruth(const std::vector<CaptureForComparison>& captures);

}  // namespace forsense3d
