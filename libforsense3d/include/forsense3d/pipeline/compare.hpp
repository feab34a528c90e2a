// Accuracy of measurements against truth.json: per method, quantity and height, overall and
// per distance, tilt and camera bin, at frame and tree level, plus the repeatability of the
// per-frame values within each tree (`forsense3d compare`).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/pipeline/measure_capture.hpp"

namespace forsense3d {

/// One measured capture with its truth.
struct CaptureForComparison {
  std::string name;  ///< how the capture is named in the outputs (its path)
  Capture capture;   ///< for the gravity of each frame and the image size
  CaptureTruth truth;
  CaptureMeasurement measurement;
};

/// The quantities compared, in output order.
inline const char* const kComparedQuantities[4] = {"d030_cm", "dbh_cm", "d270_cm", "straightness"};

/// One estimate and its truth. The estimate is NaN when the method gave none (a frame that
/// is not ok, a height out of view): such values count in n_expected but not in the errors.
struct MatchedValue {
  std::string capture;
  std::string frame;     ///< empty for tree-level values
  std::string method;    ///< "2d", "3d"
  std::string quantity;  ///< one of kComparedQuantities
  int tree_id = 0;       ///< the truth tree matched
  double estimate = 0.0, truth = 0.0;
  double distance_m = 0.0;       ///< camera to the stem axis (truth.json); NaN when unknown
  double tilt_deg = 0.0;         ///< CameraTiltDeg of the frame's gravity; NaN when unknown
  double camera_height_m = 0.0;  ///< from truth.json; NaN when unknown
  std::string camera;            ///< depth image size "WxH"
};

/// Errors of estimates against truths (pairs with a non-finite member are left out).
struct ErrorStats {
  int n = 0;
  double mae = 0, rmse = 0, bias = 0;  ///< mean |e|, sqrt(mean e^2), mean e; e = est - truth
  double r2 = 0;                       ///< of the least-squares line estimate = a truth + b
  double slope = 0, intercept = 0;     ///< a, b; NaN when the truths do not vary
  double correlation = 0;              ///< Pearson's r; NaN when either side does not vary
};
ErrorStats ComputeErrorStats(const std::vector<double>& estimates,
                             const std::vector<double>& truths);

struct AccuracyRow {
  std::string level;  ///< "frame" or "tree"
  std::string method;
  std::string quantity;
  std::string group;   ///< "all", "distance", "tilt", "camera"
  std::string bin;     ///< "all", "1-2 m", "10-15 deg", "848x480", ...
  int n_expected = 0;  ///< values with a truth
  ErrorStats stats;    ///< over those with an estimate too
};

/// Spread of the per-frame values within each tree (after the 1.5 IQR rule), over the trees
/// with at least two such values.
struct RepeatabilityRow {
  std::string method, quantity;
  int n_trees = 0;
  double mean_sd = 0, median_sd = 0, max_sd = 0;  ///< standard deviation within a tree
  double mean_pair_difference = 0;  ///< mean over trees of the mean |x_i - x_j| over pairs of
                                    ///< one tree's frames
};

struct Comparison {
  std::vector<MatchedValue> frame_values, tree_values;
  std::vector<AccuracyRow> accuracy;
  std::vector<RepeatabilityRow> repeatability;
};

/// Angle (degrees) between gravity and the nearest image axis (+/-x, +/-y): 0 for a camera held
/// level in landscape or portrait, the pitch for a pitched camera, the roll for a rolled one.
double CameraTiltDeg(const Eigen::Vector3d& gravity_down_in_camera);

/// The bin of a distance ("<1 m", "1-2 m", ..., ">=5 m"; "unknown" for NaN) and of a tilt
/// ("0-5 deg", ..., ">=25 deg"), as the tables and plots group them.
std::string DistanceBin(double distance_m);
std::string TiltBin(double tilt_deg);
/// Bins in reading order: by their lower bound, "<..." first, "unknown" last.
bool BinLess(const std::string& a, const std::string& b);
/// "D0.3", "DBH", "D2.7" or "straightness" for one of kComparedQuantities.
std::string QuantityLabel(const std::string& quantity);

/// Matches every frame row and tree row to the truth (a frame to the tree with the most stem
/// pixels in it; a capture's tree row to the tree with the most stem pixels over all frames,
/// else the first tree) and computes the tables.
Comparison CompareWithTruth(const std::vector<CaptureForComparison>& captures);

/// accuracy.csv: one line per AccuracyRow.
std::string AccuracyCsv(const Comparison& c);
/// matched.csv: one line per matched frame- and tree-level value (for plots).
std::string MatchedCsv(const Comparison& c);
/// The tables as Markdown: overall per method and height (frame and tree level), MAE per tilt
/// bin and per distance bin side by side for the methods, straightness, repeatability.
std::string FormatComparisonTables(const Comparison& c);

/// Reads an earlier `measure` output's results.json back. `capture_path` receives the capture
/// it names. Throws CaptureError naming the file when it is unreadable or malformed.
CaptureMeasurement ReadMeasurementResults(const std::string& results_json_path,
                                          std::string* capture_path);

}  // namespace forsense3d
