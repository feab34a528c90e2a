// Accuracy of measurements against truth.json: each frame and tree row matched to its truth,
// then per method, quantity and height, overall and per distance, tilt and camera bin, at frame
// and tree level, plus the repeatability of the per-frame values within each tree
// (`forsense3d compare`; its files and tables: pipeline/compare_report.hpp).
#pragma once

#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/pipeline/error_stats.hpp"
#include "forsense3d/pipeline/results.hpp"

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
enum class BinGroup { kAll, kDistance, kTilt, kCamera };
inline constexpr BinGroup kBinGroups[4] = {
    BinGroup::kAll, BinGroup::kDistance, BinGroup::kTilt, BinGroup::kCamera};
const char* ToString(BinGroup group);  ///< "all", "distance", "tilt", "camera"

/// One estimate and its truth. The estimate is NaN when the method gave none (a frame that
/// is not ok, a height out of view): such values count in n_expected but not in the errors.
struct MatchedValue {
  std::string capture;
  std::string frame;  ///< empty for tree-level values
  Method method = Method::k3d;
  Quantity quantity = Quantity::kDbh;
  TreeId tree_id;  ///< the truth tree matched
  double estimate = 0.0, truth = 0.0;
  double distance_m = 0.0;       ///< camera to the stem axis (truth.json); NaN when unknown
  double tilt_deg = 0.0;         ///< CameraTiltDeg of the frame's gravity; NaN when unknown
  double camera_height_m = 0.0;  ///< from truth.json; NaN when unknown
  std::string camera;            ///< depth image size "WxH"
  /// The bin of this value in `group` ("all", DistanceBin, TiltBin or the camera).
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

struct Comparison {
  std::vector<MatchedValue> frame_values, tree_values;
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
